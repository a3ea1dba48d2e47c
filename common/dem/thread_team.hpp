// A fixed team of threads that runs one job of `parts` parts at a time, part t on team thread
// t % size (the caller is thread 0), for the engine's per-step parallel work (drift, forces,
// list work, kinetic sums). Why not OpenMP regions: the last thread to reach a libgomp barrier
// always wakes the others with a futex syscall, and a region has two; on the VM measured, a
// region cost 2.7-3.6 us against 0.35-1.4 us for a job here, at two a 30-50 us step at N = 4000
// (bench/omp_overhead, docs/performance.md "Threads"). Here the helpers spin on an atomic between
// jobs and sleep (futex) only after a spin budget, so the hot path makes no system call. Bodies
// must not throw and must not start another job on the same team.
#pragma once
#include <atomic>
#include <cstdint>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace sj::dem {

class ThreadTeam {
 public:
  explicit ThreadTeam(int threads);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return threads_; }

  // Spins (x86 pause) before an idle helper sleeps: about 0.4 ms here (bench/omp_overhead), far
  // longer than the serial work between two jobs of a step loop, far shorter than anything a
  // user would see as a busy core.
  static constexpr int kSpinsBeforeSleep = 20000;

  // body(t) for every t in [0, parts); returns when all are done. Callers on other threads
  // take turns.
  template <class Body>
  void run(int parts, Body&& body) {
    using B = std::remove_reference_t<Body>;
    run_erased(
        parts, [](void* b, int t) { (*static_cast<B*>(b))(t); },
        const_cast<void*>(static_cast<const void*>(&body)));
  }

 private:
  void run_erased(int parts, void (*fn)(void*, int), void* body);
  void helper_loop(int me);

  const int threads_;
  std::mutex turn_;  // one job at a time
  // The job: written by the caller before epoch_ moves (release), read by helpers after.
  void (*fn_)(void*, int) = nullptr;
  void* body_ = nullptr;
  int parts_ = 0;
  bool stop_ = false;
  std::atomic<uint32_t> epoch_{0};  // one step per job; helpers wait for it to move
  std::atomic<int> done_{0};        // helpers finished with the current job
  std::atomic<int> sleepers_{0};    // helpers blocked in epoch_.wait
  std::vector<std::thread> helpers_;
};

// body(t) for t in [0, parts): on the team when there is one and more than one part, else in
// order on the calling thread.
template <class Body>
void run_parts(ThreadTeam* team, int parts, Body&& body) {
  if (team && parts > 1 && team->size() > 1) {
    team->run(parts, body);
  } else {
    for (int t = 0; t < parts; ++t) body(t);
  }
}

}  // namespace sj::dem
