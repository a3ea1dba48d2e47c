// Configuration checks, block plan, health checks and summaries for run_simulation.
#include "common/dem/run_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/dem/block_average.hpp"
#include "common/dem/block_loop.hpp"
#include "common/dem/packing.hpp"
#include "common/dem/stability.hpp"

namespace sj::dem {

Status validate_state(const SystemState& s) {
  const size_t n = s.size();
  if (n < 2) return Error{"init", "a configuration needs at least 2 disks"};
  for (auto* v : {&s.y, &s.px, &s.py, &s.omega, &s.diameter}) {
    if (v->size() != n) return Error{"init", "per-disk arrays differ in length"};
  }
  if (!(s.L > 0) || !std::isfinite(s.L)) return Error{"init.L", "must be finite and > 0"};
  if (!std::isfinite(s.strain) || !std::isfinite(s.time)) return Error{"init.strain", "must be finite"};
  for (size_t i = 0; i < n; ++i) {
    const std::string disk = "disk " + std::to_string(i);
    if (!(s.diameter[i] > 0) || !std::isfinite(s.diameter[i])) return Error{"init.diameter", disk + ": must be finite and > 0"};
    if (!(s.x[i] >= 0 && s.x[i] < s.L && s.y[i] >= 0 && s.y[i] < s.L))
      return Error{"init.position", disk + ": must be inside [0, L)"};
    if (!std::isfinite(s.px[i]) || !std::isfinite(s.py[i]) || !std::isfinite(s.omega[i]))
      return Error{"init.velocity", disk + ": must be finite"};
  }
  for (const auto& c : s.contacts) {
    if (c.i < 0 || c.j <= c.i || c.j >= int64_t(n) || !std::isfinite(c.u_t))
      return Error{"init.contact_pair", "pair (" + std::to_string(c.i) + ", " + std::to_string(c.j) +
                                            ") must have 0 <= i < j < N and a finite u_t"};
  }
  return Ok{};
}

double smallest_box_side(double largest_diameter, bool seeded) {
  const double skin = seeded ? std::max(kDefaultSkin, kPreparationSkin) : kDefaultSkin;
  return 2.0 * (largest_diameter + skin);
}

int64_t smallest_seeded_N(double phi) {
  // A few dozen disks at most for phi < 1: counting up is exact and cheap.
  const double side = smallest_box_side(kSpeciesDiameters[3], true);
  int64_t n = 4;
  while (box_side(n, phi) < side) n += 4;
  return n;
}

Status check_seeded_box(int64_t N, double phi) {
  const double side = smallest_box_side(kSpeciesDiameters[3], true);
  const double L = box_side(N, phi);
  if (L >= side) return Ok{};
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "box side L = %.4g at N = %lld, phi = %g is below %.4g = 2 (largest diameter + "
                "neighbour-list skin), where the minimum image stops being unique; the smallest N "
                "at this phi is %lld",
                L, (long long)N, phi, side, (long long)smallest_seeded_N(phi));
  return Error{"N", buf};
}

Status validate_run_config(const RunConfig& c) {
  if (!c.init && (c.N < 4 || c.N % 4 != 0)) return Error{"N", "must be a multiple of 4 and >= 4"};
  if (c.init) {
    if (auto st = validate_state(*c.init); !st.ok()) return st;
    double d_max = 0;
    for (double d : c.init->diameter) d_max = std::max(d_max, d);
    const double side = smallest_box_side(d_max, false);
    if (c.init->L < side)
      return Error{"init.L", "box side " + std::to_string(c.init->L) + " is below " +
                                 std::to_string(side) +
                                 " = 2 (largest diameter + neighbour-list skin): the minimum "
                                 "image is not unique"};
  }
  if (!c.init && !(c.phi > 0 && c.phi < 1)) return Error{"phi", "must be in (0, 1)"};
  if (!c.init) {
    if (auto st = check_seeded_box(c.N, c.phi); !st.ok()) return st;
  }
  if (c.method == Method::kSllod && !(c.gamma_dot > 0 && std::isfinite(c.gamma_dot)))
    return Error{"gamma_dot", "must be > 0 for method sllod"};
  if (!(c.dt > 0) || c.dt > dt_stability_limit(c.contact))
    return Error{"dt", "must be in (0, " + std::to_string(dt_stability_limit(c.contact)) +
                           "] (the integrator's stability limit for these contact constants)"};
  if (!(c.strain_measure > 0)) return Error{"strain_measure", "must be > 0"};
  if (!(c.strain_transient >= 0)) return Error{"strain_transient", "must be >= 0"};
  if (c.series_blocks < 4) return Error{"series_blocks", "must be >= 4"};
  if (!(c.contact.mu >= 0) || !std::isfinite(c.contact.mu)) return Error{"mu", "must be finite and >= 0"};
  if (c.contact.mu > 0 && (!(c.contact.k_t >= 0) || !(c.contact.eta_t >= 0) ||
                           !std::isfinite(c.contact.k_t) || !std::isfinite(c.contact.eta_t)))
    return Error{"k_t", "k_t and eta_t must be finite and >= 0 when mu > 0"};
  if (c.method == Method::kQuasiStatic) {
    if (!(c.qs.dgamma > 0) || !std::isfinite(c.qs.dgamma)) return Error{"qs.dgamma", "must be finite and > 0"};
    if (!(c.qs.e_th > 0) || !std::isfinite(c.qs.e_th)) return Error{"qs.e_th", "must be finite and > 0"};
    if (!(c.qs.f_tol > 0) || !std::isfinite(c.qs.f_tol)) return Error{"qs.f_tol", "must be finite and > 0"};
    if (!(c.qs.s_th >= 0) || !std::isfinite(c.qs.s_th)) return Error{"qs.s_th", "must be finite and >= 0"};
    if (c.qs.max_relax_steps < 1) return Error{"qs.max_relax_steps", "must be >= 1"};
  }
  if (c.target_rel_error && !(*c.target_rel_error > 0 && *c.target_rel_error <= 1))
    return Error{"target_rel_error", "must be in (0, 1]"};
  if (c.resume && !c.init) return Error{"resume", "a resume point needs its checkpoint configuration"};
  return Ok{};
}

BlockPlan plan_blocks(const RunConfig& c) {
  BlockPlan p;
  p.block_strain = c.strain_measure / double(c.series_blocks);
  const double per_step = c.method == Method::kSllod ? c.gamma_dot * c.dt : c.qs.dgamma;
  p.steps_per_block = std::max<int64_t>(1, std::llround(p.block_strain / per_step));
  // The transient is rounded up to whole blocks so every block has the same length.
  p.transient_blocks = int64_t(std::ceil(c.strain_transient / p.block_strain - 1e-9));
  p.measure_blocks = c.series_blocks;
  p.total_blocks = p.transient_blocks + p.measure_blocks;
  return p;
}

Status check_health(const Dynamics& d, double max_overlap_ratio, int64_t storage_i, int64_t storage_j,
                    double kinetic_energy_total) {
  const std::string at = " at step " + std::to_string(d.steps);
  if (int64_t bad = first_non_finite(d); bad >= 0)
    return Error{"", "non-finite position or momentum of disk " + std::to_string(bad) + at};
  if (max_overlap_ratio > kMaxOverlapRatio) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.1f%%", 100.0 * max_overlap_ratio);
    return Error{"", "overlap of disks " + std::to_string(d.id[storage_i]) + " and " +
                         std::to_string(d.id[storage_j]) + " reached " + buf +
                         " of their contact distance" + at +
                         " (beyond what the soft-disk model describes: lower phi, gamma_dot or dt)"};
  }
  const double per_disk = kinetic_energy_total / double(d.s.size());
  if (!(per_disk <= kMaxKineticPerDisk * stiffest_spring(d.params)))
    return Error{"", "kinetic energy runaway: " + std::to_string(per_disk) + " per disk" + at};
  return Ok{};
}

namespace {
std::vector<double> measured_column(const std::vector<SeriesRow>& rows, int64_t from,
                                    double SeriesRow::*col) {
  std::vector<double> v;
  for (size_t k = size_t(from); k < rows.size(); ++k) v.push_back(rows[k].*col);
  return v;
}
Estimate column_estimate(const std::vector<SeriesRow>& rows, int64_t from, double SeriesRow::*col) {
  return blocking_estimate(measured_column(rows, from, col));
}
}  // namespace

bool report_block(const RunConfig& c, const RunHooks& hooks, const Dynamics& d, const RunOutcome& out,
                  const BlockPlan& plan, std::chrono::steady_clock::time_point t0,
                  int64_t steps_at_start) {
  if (hooks.on_block) {
    RunProgress prog;
    prog.fraction = double(out.series.size()) / double(plan.total_blocks);
    prog.strain_done = d.s.strain - out.strain_origin;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    prog.steps_per_second = wall > 0 ? double(d.steps - steps_at_start) / wall : 0;
    prog.measuring = int64_t(out.series.size()) > plan.transient_blocks;
    if (prog.measuring) {
      prog.S = column_estimate(out.series, plan.transient_blocks, &SeriesRow::S);
      prog.P = column_estimate(out.series, plan.transient_blocks, &SeriesRow::P);
    }
    const SystemState state = export_state(d);
    BlockReport rep{out.series.back(), prog,           state,
                    out.series,        d.steps,        out.strain_origin,
                    out.summary.preparation};
    hooks.on_block(rep);
  }
  return !(hooks.should_stop && hooks.should_stop());
}

void finish_summary(const RunConfig& c, const BlockPlan& plan, int64_t steps,
                    std::chrono::steady_clock::time_point t0, RunOutcome& out) {
  RunSummary& s = out.summary;
  s.S = column_estimate(out.series, plan.transient_blocks, &SeriesRow::S);
  s.P = column_estimate(out.series, plan.transient_blocks, &SeriesRow::P);
  s.S_kin = column_estimate(out.series, plan.transient_blocks, &SeriesRow::S_kin);
  s.P_kin = column_estimate(out.series, plan.transient_blocks, &SeriesRow::P_kin);
  s.z = column_estimate(out.series, plan.transient_blocks, &SeriesRow::z);
  s.z_nr = column_estimate(out.series, plan.transient_blocks, &SeriesRow::z_nr);
  s.S_P_cov = blocking_covariance(measured_column(out.series, plan.transient_blocks, &SeriesRow::S),
                                  measured_column(out.series, plan.transient_blocks, &SeriesRow::P),
                                  s.S, s.P);
  const int64_t measured = std::max<int64_t>(0, int64_t(out.series.size()) - plan.transient_blocks);
  s.strain_measured = double(measured) * plan.block_strain;
  if (c.target_rel_error) s.target_reached = target_met(c, plan, out.series);
  s.steps = steps;
  s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace sj::dem
