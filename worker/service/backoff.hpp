// Capped exponential backoff with jitter, for a worker waiting on an unreachable server (many
// workers restarting together must not hammer it in lockstep).
#pragma once
#include <algorithm>
#include <random>

namespace sj::worker {

class Backoff {
 public:
  Backoff(double first_seconds, double cap_seconds) : first_(first_seconds), cap_(cap_seconds) {}
  // The next wait: first * 2^k capped, times a factor drawn from [0.5, 1.5).
  double next() {
    double base = std::min(cap_, first_ * double(1u << std::min(k_, 20)));
    ++k_;
    return base * std::uniform_real_distribution<double>(0.5, 1.5)(rng_);
  }
  void reset() { k_ = 0; }

 private:
  double first_, cap_;
  int k_ = 0;
  std::mt19937 rng_{std::random_device{}()};
};

}  // namespace sj::worker
