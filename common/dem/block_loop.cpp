// The shared block loop (block_loop.hpp).
#include "common/dem/block_loop.hpp"

#include <algorithm>
#include <cmath>

#include "common/dem/block_average.hpp"

namespace sj::dem {

void BlockAccumulator::add(const StepSample& sample, double area, int64_t n) {
  const StressSample s = stress_of(sample.contacts, sample.kinetic, area, n);
  sum_.S += s.S;
  sum_.P += s.P;
  sum_.S_kin += s.S_kin;
  sum_.P_kin += s.P_kin;
  sum_.kinetic_energy += s.kinetic_energy;
  sum_.z += s.z;
  S_last_ = s.S;
  if (sample.contacts.max_overlap_ratio > max_overlap_) {
    max_overlap_ = sample.contacts.max_overlap_ratio;
    max_i_ = sample.contacts.max_overlap_i;
    max_j_ = sample.contacts.max_overlap_j;
  }
  ++samples_;
}

void BlockAccumulator::add_z_nr(double z_nr) {
  z_nr_sum_ += z_nr;
  ++z_nr_samples_;
}

void BlockAccumulator::add_relaxation(int64_t md_steps, double residual) {
  relax_steps_ += md_steps;
  relax_steps_max_ = std::max(relax_steps_max_, md_steps);
  residual_max_ = std::max(residual_max_, residual);
  ++relaxations_;
}

SeriesRow BlockAccumulator::row(double strain, double time) const {
  const double inv = samples_ ? 1.0 / double(samples_) : 0.0;
  SeriesRow r;
  r.strain = strain;
  r.time = time;
  r.S = sum_.S * inv;
  r.P = sum_.P * inv;
  r.S_kin = sum_.S_kin * inv;
  r.P_kin = sum_.P_kin * inv;
  r.kinetic_energy = sum_.kinetic_energy * inv;
  r.z = sum_.z * inv;
  r.S_end = S_last_;
  r.z_nr = z_nr_samples_ ? z_nr_sum_ / double(z_nr_samples_) : 0.0;
  if (relaxations_ > 0) {
    r.relax_steps = double(relax_steps_) / double(relaxations_);
    r.relax_steps_max = double(relax_steps_max_);
    r.residual_force = residual_max_;
  }
  return r;
}

bool target_met(const RunConfig& c, const BlockPlan& plan, const std::vector<SeriesRow>& series) {
  if (!c.target_rel_error) return false;
  const int64_t measured = int64_t(series.size()) - plan.transient_blocks;
  if (measured < kMinTargetBlocks) return false;
  std::vector<double> S;
  for (size_t k = size_t(plan.transient_blocks); k < series.size(); ++k) S.push_back(series[k].S);
  const Estimate e = blocking_estimate(S);
  return e.err_reliable && std::abs(e.mean) > 0 && e.err <= *c.target_rel_error * std::abs(e.mean);
}

Status run_blocks(const RunConfig& c, const RunHooks& hooks, Dynamics& d, RunOutcome& out,
                  const BlockPlan& plan, std::chrono::steady_clock::time_point t0,
                  const BlockAdvance& advance, bool just_loaded) {
  const int64_t steps_at_start = d.steps;
  bool canonical = just_loaded;
  for (int64_t b = int64_t(out.series.size()); b < plan.total_blocks; ++b) {
    if (target_met(c, plan, out.series)) break;
    if (!canonical) {
      if (auto st = begin_block(d); !st.ok()) return st;
    }
    canonical = false;
    BlockAccumulator acc;
    if (auto st = advance(d, acc); !st.ok()) return st;
    if (auto st = check_health(d, acc.max_overlap(), acc.max_overlap_i(), acc.max_overlap_j(),
                               acc.mean_kinetic_energy());
        !st.ok())
      return st;
    out.series.push_back(acc.row(d.s.strain, d.s.time));
    if (!report_block(c, hooks, d, out, plan, t0, steps_at_start)) {
      out.status = RunOutcome::Status::kCancelled;
      return Ok{};
    }
  }
  return Ok{};
}

}  // namespace sj::dem
