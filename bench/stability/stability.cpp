// The time-step limit with friction, measured (docs/engine.md "Time step"):
// 1. the largest eigenvalue of the mass-weighted damping matrix M^-1 D (translation and spin) of
//    prepared packings, frictionless and with every contact sticking, by power iteration through
//    the engine's own force kernel (D v = -(F(eps v) - F(0)) / eps at fixed positions), and of the
//    spring matrix M^-1 K of the frictionless packing by finite differences of positions;
// 2. the stability limit of the damped velocity-Verlet scheme for those eigenvalues, and the
//    limit the validator uses (stability.hpp);
// 3. SLLOD runs of the worst case (phi = 0.95, large mu) at dt around the limit.
// Usage: sj_bench_stability [N] [seeds]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "bench/common/whole_number.hpp"
#include "common/dem/dynamics.hpp"
#include "common/dem/prepare.hpp"
#include "common/dem/rng.hpp"
#include "common/dem/stability.hpp"
#include "worker/cli/cli.hpp"

using namespace sj::dem;

namespace {

// Generalized velocity: (vx, vy) per disk, then omega per disk (frictional only).
struct Response {
  std::vector<double> fx, fy, tq;
};

Response force_at(Dynamics& d) {
  refresh_forces(d, nullptr);
  return {d.f.fx, d.f.fy, d.f.torque};
}

// Largest eigenvalue of M^-1 D by power iteration (Rayleigh quotient in the M inner product).
double damping_lambda_max(Dynamics& d, bool with_spin, int iterations) {
  const size_t n = d.s.size();
  std::fill(d.s.px.begin(), d.s.px.end(), 0.0);
  std::fill(d.s.py.begin(), d.s.py.end(), 0.0);
  std::fill(d.s.omega.begin(), d.s.omega.end(), 0.0);
  const Response f0 = force_at(d);
  std::vector<double> vx(n), vy(n), w(n, 0.0);
  Rng rng(7);
  for (size_t i = 0; i < n; ++i) {
    vx[i] = rng.uniform() - 0.5;
    vy[i] = rng.uniform() - 0.5;
    if (with_spin) w[i] = rng.uniform() - 0.5;
  }
  const double eps = 1e-9;
  double lambda = 0;
  for (int it = 0; it < iterations; ++it) {
    double norm2 = 0;  // v^T M v
    for (size_t i = 0; i < n; ++i) {
      const double I = 0.125 * d.s.diameter[i] * d.s.diameter[i];
      norm2 += vx[i] * vx[i] + vy[i] * vy[i] + I * w[i] * w[i];
    }
    const double scale = 1.0 / std::sqrt(norm2);
    for (size_t i = 0; i < n; ++i) {
      vx[i] *= scale;
      vy[i] *= scale;
      w[i] *= scale;
      d.s.px[i] = eps * vx[i];
      d.s.py[i] = eps * vy[i];
      d.s.omega[i] = eps * w[i];
    }
    const Response f1 = force_at(d);
    double vdv = 0;
    for (size_t i = 0; i < n; ++i) {
      const double I = 0.125 * d.s.diameter[i] * d.s.diameter[i];
      const double dx = -(f1.fx[i] - f0.fx[i]) / eps, dy = -(f1.fy[i] - f0.fy[i]) / eps;
      const double dt = with_spin ? -(f1.tq[i] - f0.tq[i]) / eps : 0.0;
      vdv += vx[i] * dx + vy[i] * dy + w[i] * dt;
      vx[i] = dx;  // M^-1 D v (m = 1)
      vy[i] = dy;
      w[i] = with_spin ? dt / I : 0.0;
    }
    lambda = vdv;  // v was M-normalized
  }
  std::fill(d.s.px.begin(), d.s.px.end(), 0.0);
  std::fill(d.s.py.begin(), d.s.py.end(), 0.0);
  std::fill(d.s.omega.begin(), d.s.omega.end(), 0.0);
  return lambda;
}

// Largest eigenvalue of the frictionless spring matrix (Hessian of the elastic energy) by power
// iteration with central differences of the forces in the positions (eta = 0).
double spring_lambda_max(const SystemState& start, int iterations) {
  ContactParams elastic;
  elastic.eta_n = 0;
  Dynamics d;
  if (!load_dynamics(d, start, elastic, 0.0, 0.01, 1, 0.3).ok()) return NAN;
  const size_t n = d.s.size();
  const std::vector<double> x0 = d.s.x, y0 = d.s.y;
  std::vector<double> vx(n), vy(n);
  Rng rng(11);
  for (size_t i = 0; i < n; ++i) {
    vx[i] = rng.uniform() - 0.5;
    vy[i] = rng.uniform() - 0.5;
  }
  const double eps = 1e-7;
  double lambda = 0;
  auto forces_at = [&](double s) {
    for (size_t i = 0; i < n; ++i) {
      d.s.x[i] = x0[i] + s * vx[i];
      d.s.y[i] = y0[i] + s * vy[i];
    }
    refresh_forces(d, nullptr);
    return Response{d.f.fx, d.f.fy, {}};
  };
  for (int it = 0; it < iterations; ++it) {
    double norm2 = 0;
    for (size_t i = 0; i < n; ++i) norm2 += vx[i] * vx[i] + vy[i] * vy[i];
    const double scale = 1.0 / std::sqrt(norm2);
    for (size_t i = 0; i < n; ++i) {
      vx[i] *= scale;
      vy[i] *= scale;
    }
    const Response fp = forces_at(eps), fm = forces_at(-eps);
    double vkv = 0;
    for (size_t i = 0; i < n; ++i) {
      const double kx = -(fp.fx[i] - fm.fx[i]) / (2 * eps), ky = -(fp.fy[i] - fm.fy[i]) / (2 * eps);
      vkv += vx[i] * kx + vy[i] * ky;
      vx[i] = kx;
      vy[i] = ky;
    }
    lambda = vkv;
  }
  return lambda;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = sj::worker::cli;
  CLI::App app("The time-step limit with friction, measured (docs/engine.md \"Time step\").",
               "sj_bench_stability");
  cli::configure(app);
  int64_t N = 1024;
  int seeds = 3;
  app.add_option("N", N, "particles per packing")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(1));
  app.add_option("SEEDS", seeds, "packings per case")
      ->capture_default_str()
      ->check(sj::bench::whole_number_at_least(1));
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  sj::bench::print_machine(argc, argv);
  const int iterations = 400;
  std::printf("1. Largest eigenvalues (k_n = eta_n = k_t = eta_t = 1, N = %lld, %d power iterations)\n",
              (long long)N, iterations);
  std::printf("%6s %5s %6s %12s %12s %12s %10s %10s\n", "phi", "seed", "z", "lamK_mu0", "lamD_mu0",
              "lamD_stick", "zeff_mu0", "zeff_stick");
  double worst_n = 0, worst_f = 0;
  for (double phi : {0.84, 0.90, 0.95, 0.98}) {
    for (int seed = 1; seed <= seeds; ++seed) {
      ContactParams p;
      auto start = prepared_configuration(N, phi, uint64_t(seed), p, 1);
      if (!start.ok()) {
        std::printf("prepare failed: %s\n", start.error().to_string().c_str());
        return 1;
      }
      Dynamics d0;
      load_dynamics(d0, start.value().state, p, 0.0, 0.01, 1, 0.3);
      StepSample s;
      refresh_forces(d0, &s);
      const double z = 2.0 * double(s.contacts.contacts) / double(N);
      const double lam_d0 = damping_lambda_max(d0, false, iterations);
      ContactParams sticky = p;
      sticky.mu = 1e6;  // every contact sticks: the stiffest frictional case
      Dynamics d1;
      load_dynamics(d1, start.value().state, sticky, 0.0, 0.01, 1, 0.3);
      const double lam_d1 = damping_lambda_max(d1, true, iterations);
      const double lam_k0 = spring_lambda_max(start.value().state, iterations);
      // In the form of the bound lambda <= z_eff (2 eta_n + 6 eta_t) (docs/engine.md).
      const double zn = lam_d0 / 2.0, zf = lam_d1 / 8.0;
      worst_n = std::max(worst_n, zn);
      worst_f = std::max(worst_f, zf);
      std::printf("%6.2f %5d %6.3f %12.4f %12.4f %12.4f %10.3f %10.3f\n", phi, seed, z, lam_k0, lam_d0,
                  lam_d1, zn, zf);
    }
  }
  std::printf("largest z_eff: frictionless %.3f, sticking %.3f; stability.hpp uses z_eff = %.3f\n\n",
              worst_n, worst_f, kStabilityZeff);

  std::printf("2. Stability limit of the scheme (spectral radius of its amplification matrix <= 1)\n");
  std::printf("%-34s %10s %10s\n", "case", "lambda_D", "dt_crit");
  for (double lam : {worst_n * 2.0, worst_f * 8.0}) {
    std::printf("%-34s %10.4f %10.5f\n", lam == worst_n * 2.0 ? "measured worst, frictionless" : "measured worst, sticking",
                lam, scheme_dt_critical(lam, lam));
  }
  for (double mu : {0.0, 1.0}) {
    ContactParams p;
    p.mu = mu;
    std::printf("validator limit (defaults, mu = %g): dt <= %.5f\n", mu, dt_stability_limit(p));
  }
  std::printf("\n3. SLLOD at phi = 0.95, gamma_dot = 1e-4, N = 256, seed 2: strain 0.002, then S and\n"
              "   P_kin averaged over a further 0.004 (stepped directly, past the validator's limit too)\n");
  std::printf("%8s %8s %14s %14s %s\n", "mu", "dt", "S", "P_kin", "status");
  ContactParams base;
  auto start = prepared_configuration(256, 0.95, 2, base, 1);
  if (!start.ok()) return 1;
  for (double mu : {0.0, 1.0, 1000.0}) {
    for (double dt : {0.0125, 0.025, 0.04, 0.05, 0.06, 0.07, 0.08, 0.1}) {
      ContactParams p;
      p.mu = mu;
      Dynamics d;
      load_dynamics(d, start.value().state, p, 1e-4, dt, 1, 0.2);
      const int64_t warm = std::llround(0.002 / (1e-4 * dt)), meas = std::llround(0.004 / (1e-4 * dt));
      double S = 0, Pk = 0;
      int64_t samples = 0;
      bool ok = true;
      const double area = d.s.L * d.s.L;
      for (int64_t k = 0; k < warm + meas && ok; ++k) {
        StepSample smp;
        const bool take = k >= warm && k % 10 == 0;
        ok = sllod_step(d, take ? &smp : nullptr);
        if (ok && take) {
          S += -smp.contacts.sxy / area;
          Pk += 0.5 * smp.kinetic.p2 / area;
          ++samples;
        }
      }
      std::printf("%8g %8.4f %14.6g %14.3g %s (limit %.4f)\n", mu, dt, ok ? S / samples : NAN,
                  ok ? Pk / samples : NAN, ok ? "done" : d.failure.c_str(), dt_stability_limit(p));
    }
  }
  return 0;
}
