// SLLOD steps as a job takes them (common/dem/run.cpp): groups through sllod_steps that end at
// each sample, one every sample_every steps (0: none), so every step but a group's last also
// does the next step's first half in its force loop.
#pragma once
#include <algorithm>

#include "common/dem/dynamics.hpp"

namespace sj::bench {

// False (with d.failure) if a step failed.
inline bool sampled_steps(sj::dem::Dynamics& d, long steps, long sample_every) {
  sj::dem::StepSample sample;
  for (long k = 0; k < steps;) {
    const long group =
        sample_every > 0 ? std::min(sample_every - k % sample_every, steps - k) : steps - k;
    const bool take = sample_every > 0 && (k + group) % sample_every == 0;
    if (!sj::dem::sllod_steps(d, group, take ? &sample : nullptr)) return false;
    k += group;
  }
  return true;
}

}  // namespace sj::bench
