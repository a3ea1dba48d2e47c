#include "common/dem/thread_team.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define SJ_CPU_RELAX() _mm_pause()
#else
#define SJ_CPU_RELAX() std::atomic_signal_fence(std::memory_order_seq_cst)
#endif

namespace sj::dem {
namespace {

// Spins of the caller waiting for the helpers before it yields its core (a helper descheduled).
constexpr int kSpinsBeforeYield = 1 << 16;

}  // namespace

ThreadTeam::ThreadTeam(int threads) : threads_(threads < 1 ? 1 : threads) {
  helpers_.reserve(threads_ - 1);
  for (int me = 1; me < threads_; ++me) helpers_.emplace_back([this, me] { helper_loop(me); });
}

ThreadTeam::~ThreadTeam() {
  {
    std::lock_guard<std::mutex> lock(turn_);
    stop_ = true;
    epoch_.fetch_add(1, std::memory_order_seq_cst);
    epoch_.notify_all();
  }
  for (auto& h : helpers_) h.join();
}

void ThreadTeam::run_erased(int parts, void (*fn)(void*, int), void* body) {
  std::lock_guard<std::mutex> lock(turn_);
  fn_ = fn;
  body_ = body;
  parts_ = parts;
  done_.store(0, std::memory_order_relaxed);
  // seq_cst with the helpers' sleepers_ increment: either a helper sees the new epoch before it
  // sleeps, or this sees it asleep and wakes it (no lost wake-up).
  epoch_.fetch_add(1, std::memory_order_seq_cst);
  if (sleepers_.load(std::memory_order_seq_cst) > 0) epoch_.notify_all();
  const int threads = size();
  for (int t = 0; t < parts; t += threads) fn(body, t);
  const int helpers = threads - 1;
  for (int spins = 0; done_.load(std::memory_order_acquire) < helpers;) {
    if (++spins < kSpinsBeforeYield) {
      SJ_CPU_RELAX();
    } else {
      std::this_thread::yield();
      spins = 0;
    }
  }
}

void ThreadTeam::helper_loop(int me) {
  uint32_t seen = 0;
  for (;;) {
    uint32_t now;
    for (int spins = 0; (now = epoch_.load(std::memory_order_acquire)) == seen;) {
      if (++spins < kSpinsBeforeSleep) {
        SJ_CPU_RELAX();
        continue;
      }
      sleepers_.fetch_add(1, std::memory_order_seq_cst);
      if (epoch_.load(std::memory_order_seq_cst) == seen)
        epoch_.wait(seen, std::memory_order_seq_cst);
      sleepers_.fetch_sub(1, std::memory_order_seq_cst);
      spins = 0;
    }
    seen = now;
    if (stop_) return;
    const int threads = size();
    for (int t = me; t < parts_; t += threads) fn_(body_, t);
    done_.fetch_add(1, std::memory_order_release);
  }
}

}  // namespace sj::dem
