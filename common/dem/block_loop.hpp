// The one block loop of both drivers (SLLOD and quasi-static): a run is a sequence of output
// blocks of equal strain; each block begins at a canonical state (begin_block), accumulates the
// stress samples its driver produces, is checked for health, becomes a /series row and is
// reported. The loop also stops a run whose target error is reached (RunConfig::target_rel_error).
#pragma once
#include <chrono>
#include <cstdint>
#include <functional>

#include "common/dem/run.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stress.hpp"
#include "common/dem/working_set.hpp"

namespace sj::dem {

// Sums over one block's samples (MD steps of SL, relaxed states of QS).
class BlockAccumulator {
 public:
  void add(const StepSample& sample, double area, int64_t n);
  void add_z_nr(double z_nr);
  void add_relaxation(int64_t md_steps, double residual);

  int64_t samples() const { return samples_; }
  double max_overlap() const { return max_overlap_; }
  int64_t max_overlap_i() const { return max_i_; }
  int64_t max_overlap_j() const { return max_j_; }
  double mean_kinetic_energy() const { return samples_ ? sum_.kinetic_energy / double(samples_) : 0; }
  SeriesRow row(double strain, double time) const;

 private:
  StressSample sum_;
  double S_last_ = 0, z_nr_sum_ = 0;
  int64_t z_nr_samples_ = 0, samples_ = 0;
  double max_overlap_ = 0;
  int64_t max_i_ = -1, max_j_ = -1;
  int64_t relax_steps_ = 0, relax_steps_max_ = 0, relaxations_ = 0;
  double residual_max_ = 0;
};

// Advances the working system through one block, adding its samples.
using BlockAdvance = std::function<Status(Dynamics&, BlockAccumulator&)>;

// True when the measured rows already meet c.target_rel_error (false without a target).
bool target_met(const RunConfig& c, const BlockPlan& plan, const std::vector<SeriesRow>& series);

// Runs the blocks from out.series.size() on (a resumed run continues where its series ends).
// Sets out.status to kCancelled when should_stop asked; errors end the loop. just_loaded: d is as
// load_dynamics left it, which is the canonical state begin_block would make (both are start_from
// of the same state), so the first block begins without making it again.
Status run_blocks(const RunConfig& c, const RunHooks& hooks, Dynamics& d, RunOutcome& out,
                  const BlockPlan& plan, std::chrono::steady_clock::time_point t0,
                  const BlockAdvance& advance, bool just_loaded);

}  // namespace sj::dem
