// Quasi-static shear (spec/model.md "Quasi-static shear", docs/quasi_static.md): each QS step is
// an affine step followed by a relaxation to mechanical equilibrium; the relaxed state, at rest,
// is the sample.
#include "common/dem/quasi_static.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/dem/autocorrelation.hpp"
#include "common/dem/dynamics.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/rattlers.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/stability.hpp"

namespace sj::dem {
namespace {

struct Relaxed {
  int64_t md_steps = 0;
  double residual = 0;  // largest net force or torque of the relaxed state at rest
};

void stop_all(Dynamics& d) {
  std::fill(d.s.px.begin(), d.s.px.end(), 0.0);
  std::fill(d.s.py.begin(), d.s.py.end(), 0.0);
  if (d.frictional) std::fill(d.s.omega.begin(), d.s.omega.end(), 0.0);
}

// Relaxes after an affine step until the state is in mechanical equilibrium: kinetic energy per
// disk below e_th (the paper's criterion) and every net force and torque below f_tol. The kinetic
// criterion alone is met a few steps after a small affine step, far from balance; the force
// criterion is what makes the state relaxed. Once both hold, the disks are stopped (the discarded
// kinetic energy is below e_th per disk) and the criterion is checked again at rest, so the
// recorded state is balanced by its elastic forces alone. A state in which no disk feels a force
// is relaxed at once. Damped dynamics (the paper's) or FIRE, which mixes velocities towards the
// forces and grows dt up to the stability limit (stability.hpp, spins included).
Result<Relaxed> relax(Dynamics& d, const QuasiStaticParams& q, double dt_job, double dt_max) {
  const double n = double(d.s.size());
  const bool fire_on = q.relax == Relaxation::kFire;
  // FIRE minimises the elastic energy: the dashpots are off while it runs (they would only damp
  // its inertia and cap dt at the damped limit), and dt may grow to the elastic limit.
  const ContactParams kept = d.params;
  if (fire_on) {
    d.params.eta_n = 0.0;
    d.params.eta_t = 0.0;
  }
  FireOptions fire_options;
  fire_options.dt_max = fire_on ? dt_stability_limit(d.params) : dt_max;
  FireMixState fire{fire_options.alpha_start, 0};
  d.dt = dt_job;
  struct Restore {
    Dynamics& d;
    ContactParams p;
    ~Restore() { d.params = p; }
  } restore{d, kept};
  // The force test first: the kinetic one holds a few steps after an affine step, long before
  // the forces balance, so the force test decides almost every step, and the kinetic energy (a
  // serial sum, bound by its additions' latency) is summed only once the forces are in balance.
  // Neither test has side effects: the order changes no result.
  auto balanced = [&] {
    return residual(d).worst() < q.f_tol && kinetic_energy(d) / n < q.e_th;
  };
  int64_t k = 0;
  for (;;) {
    if (balanced()) {
      stop_all(d);
      refresh_forces(d, nullptr);
      const double at_rest = residual(d).worst();
      if (at_rest < q.f_tol) {
        d.dt = dt_job;
        return Relaxed{k, at_rest};
      }
    }
    if (k == q.max_relax_steps) break;
    ++k;
    if (!sllod_step(d, nullptr)) return Error{"", d.failure};
    if (q.relax == Relaxation::kFire) fire_mix(d, fire, fire_options);
  }
  d.dt = dt_job;
  const Residual r = residual(d);
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "relaxation did not reach mechanical equilibrium (kinetic energy per disk < e_th = %g "
                "and largest force and torque < f_tol = %g) within %lld steps at strain %.9g: it "
                "ended at kinetic energy per disk %.3g, largest force %.3g, torque %.3g (raise "
                "qs.max_relax_steps, or use qs.relax \"fire\")",
                q.e_th, q.f_tol, static_cast<long long>(q.max_relax_steps), d.s.strain,
                kinetic_energy(d) / n, r.force, r.torque);
  return Error{"qs.max_relax_steps", buf};
}

}  // namespace

BlockAdvance quasi_static_block(const RunConfig& c, const BlockPlan& plan) {
  const double dt_max = dt_stability_limit(c.contact);
  return [&c, dt_max, steps = plan.steps_per_block](Dynamics& d, BlockAccumulator& acc) -> Status {
    const double area = d.s.L * d.s.L;
    const int64_t n = int64_t(d.s.size());
    for (int64_t k = 0; k < steps; ++k) {
      affine_shear(d, c.qs.dgamma);
      if (auto st = forces_after_move(d); !st.ok()) return st;
      auto relaxed = relax(d, c.qs, c.dt, dt_max);
      if (!relaxed.ok()) return relaxed.error();
      StepSample sample;  // the relaxed state's stress at rest (refresh never advances history)
      refresh_forces(d, &sample);
      acc.add(sample, area, n);
      acc.add_z_nr(rattler_free_contacts(d).z_nr);
      acc.add_relaxation(relaxed.value().md_steps, relaxed.value().residual);
    }
    return Ok{};
  };
}

void finish_quasi_static_summary(const RunConfig& c, const BlockPlan& plan, RunOutcome& out) {
  RunSummary& s = out.summary;
  // One sample per measured block: its last relaxed state (docs/quasi_static.md), counted as
  // jammed when its S exceeds s_th. Blocks of one trajectory may still be correlated: the
  // effective count follows from the autocorrelation of the indicator and of S_end.
  std::vector<double> indicator, s_end;
  for (size_t k = size_t(plan.transient_blocks); k < out.series.size(); ++k) {
    indicator.push_back(out.series[k].S_end > c.qs.s_th ? 1.0 : 0.0);
    s_end.push_back(out.series[k].S_end);
  }
  int64_t jammed = 0;
  for (double v : indicator) jammed += v > 0;
  if (!indicator.empty()) s.jammed_fraction = double(jammed) / double(indicator.size());
  s.jammed_samples = int64_t(indicator.size());
  s.jammed_samples_effective = effective_samples({indicator, s_end});
  // Relaxation cost and quality over the whole job (every block has the same number of QS steps).
  RelaxationStats r;
  for (const auto& row : out.series) {
    r.steps_mean += row.relax_steps;
    r.steps_max = std::max(r.steps_max, int64_t(row.relax_steps_max));
    r.residual_max = std::max(r.residual_max, row.residual_force);
  }
  if (!out.series.empty()) r.steps_mean /= double(out.series.size());
  s.relaxation = r;
}

}  // namespace sj::dem
