// This worker's measured speed in particle-steps per second (disks x MD steps), over the jobs it
// ran so far, for sizing claims under a time limit. Before the first job it answers an assumed
// rate, which should be low: a too-small claim wastes a little time, a too-big one the allocation.
#pragma once

namespace sj::worker {

class Throughput {
 public:
  explicit Throughput(double assumed_rate) : assumed_(assumed_rate) {}
  // One job's (or one run's) work; runs shorter than a millisecond carry no information.
  void add(double particle_steps, double seconds) {
    if (!(seconds > 1e-3) || !(particle_steps > 0)) return;
    steps_ += particle_steps;
    seconds_ += seconds;
  }
  bool measured() const { return seconds_ > 0; }
  // Pooled over all runs (total work / total time), so long jobs weigh by their length.
  double rate() const { return measured() ? steps_ / seconds_ : assumed_; }

 private:
  double assumed_;
  double steps_ = 0, seconds_ = 0;
};

}  // namespace sj::worker
