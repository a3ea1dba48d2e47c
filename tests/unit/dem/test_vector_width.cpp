// Every vector width this build and CPU run gives the bits of the SSE2 baseline: one force
// evaluation (sampled, history stepped) and a trajectory through the vectorized drift, with disks
// crossing the box edges and the seam. On a CPU without AVX the wider widths are skipped, and the
// test says so.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "common/dem/drift.hpp"
#include "common/dem/dynamics.hpp"
#include "common/dem/observables.hpp"
#include "common/dem/vector_width.hpp"
#include "tests/support/tiny_systems.hpp"

using namespace sj::dem;
using sj::test::frictional_state;

namespace {

struct Outcome {
  std::vector<double> fx, fy, torque, ut_next, x, y, px, py, omega;
  double sxy = 0, syy = 0;
  int64_t contacts = 0;
};

Outcome run_at(VectorWidth w, const SystemState& s, const ContactParams& p) {
  EXPECT_EQ(set_vector_width(w), w);
  Outcome o;
  Dynamics d;
  EXPECT_TRUE(load_dynamics(d, s, p, 0.3, 0.02, 1, 0.2).ok());
  StepSample sample;
  compute_forces(d, &sample.contacts, false);
  o.fx = d.f.fx;
  o.fy = d.f.fy;
  o.torque = d.f.torque;
  o.ut_next = d.ut_next;
  o.sxy = sample.contacts.sxy;
  o.syy = sample.contacts.syy;
  o.contacts = sample.contacts.contacts;
  for (int k = 0; k < 200; ++k) EXPECT_TRUE(sllod_step(d, k % 10 == 9 ? &sample : nullptr));
  const SystemState e = export_state(d);
  o.x = e.x;
  o.y = e.y;
  o.px = e.px;
  o.py = e.py;
  o.omega = e.omega;
  return o;
}

class WidthsAgree : public ::testing::TestWithParam<double> {};

TEST_P(WidthsAgree, EveryWidthGivesTheBaselineBits) {
  ContactParams p;
  p.mu = GetParam();
  // Fast disks (p_scale 2) cross the box edges and the seam within the 200 steps.
  SystemState s = frictional_state(600, 0.86, 21, 0.37);
  for (size_t i = 0; i < s.size(); ++i) {
    s.px[i] *= 10.0;
    s.py[i] *= 10.0;
  }
  const Outcome base = run_at(VectorWidth::kSse2, s, p);
  ASSERT_GT(base.contacts, 0);
  int compared = 0;
  for (VectorWidth w : {VectorWidth::kAvx2, VectorWidth::kAvx512}) {
    if (!runs_vector_width(w)) {
      std::printf("skipping %s: not supported by this build or CPU\n", vector_width_name(w));
      continue;
    }
    const Outcome o = run_at(w, s, p);
    EXPECT_EQ(o.fx, base.fx) << vector_width_name(w);
    EXPECT_EQ(o.fy, base.fy) << vector_width_name(w);
    EXPECT_EQ(o.torque, base.torque) << vector_width_name(w);
    EXPECT_EQ(o.ut_next, base.ut_next) << vector_width_name(w);
    EXPECT_EQ(o.sxy, base.sxy);
    EXPECT_EQ(o.syy, base.syy);
    EXPECT_EQ(o.contacts, base.contacts);
    EXPECT_EQ(o.x, base.x) << vector_width_name(w);
    EXPECT_EQ(o.y, base.y);
    EXPECT_EQ(o.px, base.px);
    EXPECT_EQ(o.py, base.py);
    EXPECT_EQ(o.omega, base.omega);
    ++compared;
  }
  set_vector_width(VectorWidth::kAvx512);
  std::printf("compared %d wider widths with sse2\n", compared);
}

INSTANTIATE_TEST_SUITE_P(Laws, WidthsAgree, ::testing::Values(0.0, 0.4));

// The drift's vector loop, its wrap afterwards and its speed check, against the scalar rule
// written out here: disks inside, outside on every side, several box lengths away, and a NaN.
TEST(Drift, MatchesTheScalarRuleAndCountsANaNAsInfinitelyFast) {
  const double L = 10.0, dt = 0.1, g = 0.5;
  LeesEdwardsBox box(L, 0.37);
  std::vector<double> x{1, 9.99, 0.001, 5, 5, 3, 7, 2}, y{1, 5, 5, 9.999, 0.0005, 3, 7, 2};
  std::vector<double> px{0.1, 3, -3, 0.2, -0.2, 400, -0.1, 0}, py{0.1, 0, 0, 2, -2, -300, 0.3, 0};
  std::vector<double> fx{0.5, 0, 0, 0, 0, 0, 1, 0}, fy{-0.5, 0, 0, 0, 0, 0, 2, 0};
  const size_t n = x.size();
  for (VectorWidth w : {VectorWidth::kSse2, VectorWidth::kAvx2, VectorWidth::kAvx512}) {
    if (!runs_vector_width(w)) continue;
    set_vector_width(w);
    std::vector<double> X = x, Y = y, PX = px, PY = py, VX(n), VY(n), FX = fx, FY = fy;
    const DriftArrays a{X.data(),  Y.data(),  PX.data(), PY.data(),
                        FX.data(), FY.data(), VX.data(), VY.data()};
    const double vmax2 = drift_range(a, 0, int64_t(n), dt, g, box);
    double want_vmax2 = 0;
    for (size_t i = 0; i < n; ++i) {
      const double ax = fx[i] - g * py[i], ay = fy[i];
      const double pxh = px[i] + 0.5 * dt * ax, pyh = py[i] + 0.5 * dt * ay;
      const double yn0 = y[i] + dt * pyh;
      double xn = x[i] + dt * (pxh + g * 0.5 * (y[i] + yn0)), yn = yn0;
      box.wrap(xn, yn);
      EXPECT_EQ(X[i], xn) << vector_width_name(w) << " disk " << i;
      EXPECT_EQ(Y[i], yn) << vector_width_name(w) << " disk " << i;
      EXPECT_EQ(PX[i], pxh);
      EXPECT_EQ(VX[i], px[i] + dt * ax);
      EXPECT_EQ(VY[i], py[i] + dt * ay);
      EXPECT_TRUE(X[i] >= 0 && X[i] < L && Y[i] >= 0 && Y[i] < L);
      // The drift consumes the forces: +0.0 each, what the force loop would zero them to.
      EXPECT_TRUE(FX[i] == 0.0 && !std::signbit(FX[i]) && FY[i] == 0.0 && !std::signbit(FY[i]));
      want_vmax2 = std::max(want_vmax2, pxh * pxh + pyh * pyh);
    }
    EXPECT_EQ(vmax2, want_vmax2);
    std::vector<double> bad_px = px;
    bad_px[6] = NAN;
    std::vector<double> X2 = x, Y2 = y, PY2 = py, FX2 = fx, FY2 = fy;
    const DriftArrays b{X2.data(),  Y2.data(),  bad_px.data(), PY2.data(),
                        FX2.data(), FY2.data(), VX.data(),     VY.data()};
    EXPECT_EQ(drift_range(b, 0, int64_t(n), dt, g, box), HUGE_VAL) << vector_width_name(w);
  }
}

TEST(Drift, SpinHalfMatchesTheScalarRuleAndConsumesTheTorques) {
  const double dt = 0.05;
  const std::vector<double> w{0.1, -2, 0, 3e-3, 7, -0.5}, tq{1, 0.5, -2, 0, -1e-3, 4};
  const std::vector<double> dia{1, 1.4, 1, 1.4, 1, 1.4};
  std::vector<double> inv_i(w.size());
  for (size_t i = 0; i < w.size(); ++i) inv_i[i] = 8.0 / (dia[i] * dia[i]);
  for (VectorWidth v : {VectorWidth::kSse2, VectorWidth::kAvx2, VectorWidth::kAvx512}) {
    if (!runs_vector_width(v)) continue;
    set_vector_width(v);
    std::vector<double> W = w, WP(w.size()), TQ = tq;
    const double max2 = spin_drift_range(W.data(), WP.data(), TQ.data(), inv_i.data(), dia.data(),
                                         0, int64_t(w.size()), dt);
    double want = 0;
    for (size_t i = 0; i < w.size(); ++i) {
      const double alpha = tq[i] * inv_i[i];
      EXPECT_EQ(WP[i], dia[i] * (w[i] + dt * alpha)) << vector_width_name(v) << " disk " << i;
      EXPECT_EQ(W[i], w[i] + 0.5 * dt * alpha);
      EXPECT_TRUE(TQ[i] == 0.0 && !std::signbit(TQ[i]));
      const double rim = 0.5 * dia[i] * W[i];
      want = std::max(want, rim * rim);
    }
    EXPECT_EQ(max2, want) << vector_width_name(v);
  }
}

// The residual's maxima (force_peaks) against the serial rule written out here, in every width and
// at every length around the vector widths (so the remainder loops run too): forces of all
// magnitudes, subnormal and zero ones, the largest at each position, and a NaN (of either sign,
// in the force or the torque), which counts as infinite, as an infinite force does.
TEST(ForcePeaks, MatchTheSerialMaximaAndCountANaNAsInfinite) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double tiny = std::numeric_limits<double>::denorm_min();
  for (VectorWidth v : {VectorWidth::kSse2, VectorWidth::kAvx2, VectorWidth::kAvx512}) {
    if (!runs_vector_width(v)) continue;
    set_vector_width(v);
    for (int64_t n : {0, 1, 3, 7, 8, 9, 15, 16, 17, 31, 33, 100, 1024}) {
      std::vector<double> fx(n), fy(n), tq(n);
      for (int64_t i = 0; i < n; ++i) {
        const double scale = std::pow(10.0, -int(i % 7) * 3);
        fx[i] = u(rng) * scale;
        fy[i] = i % 5 == 0 ? 0.0 : u(rng) * scale;
        tq[i] = i % 11 == 3 ? -0.0 : i % 13 == 4 ? tiny : u(rng) * scale;
      }
      for (int64_t top = 0; top < std::min<int64_t>(n, 20); ++top) {
        std::vector<double> FX = fx, TQ = tq;
        FX[top] = 3.0;
        TQ[top] = -5.0;
        double want_f2 = 0, want_t = 0;
        for (int64_t i = 0; i < n; ++i) {
          want_f2 = std::max(want_f2, FX[i] * FX[i] + fy[i] * fy[i]);
          want_t = std::max(want_t, std::abs(TQ[i]));
        }
        const ForcePeaks p = force_peaks(FX.data(), fy.data(), TQ.data(), n);
        EXPECT_EQ(p.f2, want_f2) << vector_width_name(v) << " n " << n << " top " << top;
        EXPECT_EQ(p.torque, want_t) << vector_width_name(v) << " n " << n << " top " << top;
        EXPECT_EQ(force_peaks(FX.data(), fy.data(), nullptr, n).torque, 0.0);
      }
      if (n == 0) {
        EXPECT_EQ(force_peaks(fx.data(), fy.data(), tq.data(), 0).f2, 0.0);
        continue;
      }
      const double nan = std::numeric_limits<double>::quiet_NaN();
      for (double bad : {nan, -nan, HUGE_VAL, -HUGE_VAL}) {
        std::vector<double> FY = fy, TQ = tq;
        FY[n - 1] = bad;
        TQ[n / 2] = bad;
        const ForcePeaks p = force_peaks(fx.data(), FY.data(), TQ.data(), n);
        EXPECT_EQ(p.f2, HUGE_VAL) << vector_width_name(v) << " n " << n << " value " << bad;
        EXPECT_EQ(p.torque, HUGE_VAL) << vector_width_name(v) << " n " << n << " value " << bad;
      }
    }
  }
}

}  // namespace
