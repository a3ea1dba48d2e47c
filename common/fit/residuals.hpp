// Residual functors of the three models (spec/model.md), Ceres style: const data, templated
// operator(), one double per parameter block. All positive scales enter as logs (see fit_engine.hpp).
#pragma once
#include <ceres/jet.h>

#include <cmath>

namespace sj::fit::detail {

// Scalar part of a double or a Jet, for branch decisions that must not depend on derivatives.
inline double scalar_of(double v) { return v; }
template <typename T, int N>
double scalar_of(const ceres::Jet<T, N>& v) {
  return v.a;
}

// log(1 + exp(u)) without overflow for large u or loss for very negative u.
template <typename T>
T softplus(const T& u) {
  using std::exp;
  using std::log1p;
  if (scalar_of(u) > 0) return u + log1p(exp(-u));
  return log1p(exp(u));
}

// Jammed fraction f(phi, L) = {1 + tanh(((phi - phi_J) L^alpha + b)/dx)}/2 against k = f n of n
// jammed samples, n the effective number of independent samples (non-integer is fine: the
// deviance below is defined for any n > 0). The residual is the signed binomial deviance, sign(f -
// p) sqrt(2 n KL(f || p)), so the least-squares minimum is the binomial maximum likelihood and f =
// 0 or 1 points need no special variance: their deviance, 2 n log(1/(1-p)) or 2 n log(1/p), is
// finite for every 0 < p < 1.
struct JammedFractionResidual {
  JammedFractionResidual(double phi, double log_L, double f, double n)
      : phi_(phi), log_L_(log_L), f_(f), n_(n) {}

  template <typename T>
  bool operator()(const T* phi_J, const T* alpha, const T* b, const T* log_dx, T* r) const {
    using std::exp;
    using std::sqrt;
    const T u = ((phi_ - phi_J[0]) * exp(alpha[0] * log_L_) + b[0]) * exp(-log_dx[0]);
    if (f_ <= 0) return edge(u, T(1.0), r);   // deviance 2 n log(1/(1-p))
    if (f_ >= 1) return edge(-u, T(-1.0), r);  // deviance 2 n log(1/p)
    // p = (1 + tanh u)/2 = 1/(1 + exp(-2u)); in logs so p never rounds to exactly 0 or 1.
    const T log_p = -softplus(T(-2.0) * u);
    const T log_q = -softplus(T(2.0) * u);
    const T d = 2 * n_ * (f_ * (std::log(f_) - log_p) + (1 - f_) * (std::log(1 - f_) - log_q));
    if (scalar_of(d) < 1e-12) {
      // sqrt has no derivative at 0; to first order the deviance residual is the Pearson one.
      r[0] = (f_ - exp(log_p)) * sqrt(n_) * exp(T(-0.5) * (log_p + log_q));
      return true;
    }
    r[0] = (scalar_of(log_p) < std::log(f_) ? T(1.0) : T(-1.0)) * sqrt(d);
    return true;
  }

  // All samples unjammed (or, mirrored, all jammed): r = -sqrt(2 n softplus(2u)). Far from the
  // transition sqrt(softplus(2u)) -> exp(u), written so to keep a finite derivative where the
  // softplus itself underflows.
  template <typename T>
  bool edge(const T& u, const T& sign, T* r) const {
    using std::exp;
    using std::sqrt;
    if (scalar_of(u) < -15) {
      r[0] = -sign * sqrt(2 * n_) * exp(u);
    } else {
      r[0] = -sign * sqrt(2 * n_ * softplus(T(2.0) * u));
    }
    return true;
  }

  const double phi_, log_L_, f_, n_;
};

// The critical scaling form of one quantity V (S or P), as log V:
//   x = (phi - phi_J) / gdot^beta,  V = gdot^(beta y) V0 (1 + A x^y)            (x > 0)
//                                   V = gdot^(beta y) V0 / (1 + B |x|^(2/beta - y)) (x < 0).
template <typename T>
T scaling_log_form(double phi, double log_gd, const T& phi_J, const T& beta, const T& y,
                   const T& log_V0, const T& log_A, const T& log_B) {
  using std::exp;
  using std::log;
  const T x = (phi - phi_J) * exp(-beta * log_gd);
  T log_Vf = log_V0;
  if (scalar_of(x) > 0) {
    log_Vf += softplus(log_A + y * log(x));
  } else if (scalar_of(x) < 0) {
    log_Vf -= softplus(log_B + (T(2.0) / beta - y) * log(-x));
  }  // x == 0 exactly: Vf = V0 on both branches
  return beta * y * log_gd + log_Vf;
}

// One quantity V (S or P) of the critical scaling form in log space weighted by V / V_err.
// S uses (phi_J, beta, y_phi, S0, A_s, B_s); P uses (phi_J, beta, y_phi_p, P0, A_p, B_p).
struct ScalingResidual {
  ScalingResidual(double phi, double log_gamma_dot, double log_V, double weight)
      : phi_(phi), log_gd_(log_gamma_dot), log_V_(log_V), w_(weight) {}

  template <typename T>
  bool operator()(const T* phi_J, const T* beta, const T* y, const T* log_V0, const T* log_A,
                  const T* log_B, T* r) const {
    r[0] = (log_model(phi_J[0], beta[0], y[0], log_V0[0], log_A[0], log_B[0]) - log_V_) * w_;
    return true;
  }

  template <typename T>
  T log_model(const T& phi_J, const T& beta, const T& y, const T& log_V0, const T& log_A,
              const T& log_B) const {
    return scaling_log_form(phi_, log_gd_, phi_J, beta, y, log_V0, log_A, log_B);
  }

  const double phi_, log_gd_, log_V_, w_;
};

// Parameter blocks of the joint scaling residual, in this order (one double each).
enum ScalingBlock {
  kSbPhiJ,
  kSbBeta,
  kSbYphi,
  kSbYphiP,
  kSbS0,
  kSbP0,
  kSbAs,
  kSbAp,
  kSbBs,
  kSbBp,
  kSbCs,
  kSbCp,
  kSbOmega,  // present with corrections to scaling only
  kSbCount
};

// S and P of one state point, with their correlation and optionally the leading correction to
// scaling, V -> V (1 + c (gdot / gdot_ref)^omega). Residuals: the point's (log S, log P)
// deviations whitened by the Cholesky factor of their 2x2 covariance,
//   C = [[sS^2, rho sS sP], [rho sS sP, sP^2]],  sV = V_err / V (delta method),
// so that the sum of squares is the bivariate Gaussian chi2. A point with one side has one
// residual, (log model - log V) / sV. Used through ceres::DynamicAutoDiffCostFunction.
struct ScalingJointResidual {
  double phi = 0, log_gd = 0, log_t = 0;  // log_t = log(gdot / gdot_ref) <= 0
  bool has_S = false, has_P = false, corrections = false;
  double log_S = 0, sd_S = 1, log_P = 0, sd_P = 1, rho = 0;

  int n_residuals() const { return int(has_S) + int(has_P); }

  template <typename T>
  T side(const T* const* p, bool is_S) const {
    using std::exp;
    using std::log1p;
    const int y = is_S ? kSbYphi : kSbYphiP, v0 = is_S ? kSbS0 : kSbP0;
    const int a = is_S ? kSbAs : kSbAp, b = is_S ? kSbBs : kSbBp, c = is_S ? kSbCs : kSbCp;
    T m = scaling_log_form(phi, log_gd, p[kSbPhiJ][0], p[kSbBeta][0], p[y][0], p[v0][0], p[a][0],
                           p[b][0]);
    if (corrections) m += log1p(p[c][0] * exp(p[kSbOmega][0] * log_t));
    return m - (is_S ? log_S : log_P);
  }

  template <typename T>
  bool operator()(const T* const* p, T* r) const {
    using std::sqrt;
    if (has_S && has_P) {
      const T eS = side(p, true), eP = side(p, false);
      // L = [[sd_S, 0], [rho sd_P, sd_P sqrt(1 - rho^2)]]; r = L^-1 e.
      r[0] = eS / sd_S;
      r[1] = (eP / sd_P - rho * r[0]) / std::sqrt(1 - rho * rho);
      return true;
    }
    r[0] = has_S ? side(p, true) / sd_S : side(p, false) / sd_P;
    return true;
  }
};

// One quantity of the frictional power law, V = Amp (phi - phi_S)^y, in log space weighted by
// V_err / V. phi_S = phi_min - exp(t), phi_min the lowest phi of this mu, so every point used lies
// above phi_S by construction. S uses (t_mu, A@mu, y_phi); P uses (t_mu, B, y_phi_p).
struct FrictionalResidual {
  FrictionalResidual(double phi, double phi_min, double log_V, double weight)
      : phi_(phi), phi_min_(phi_min), log_V_(log_V), w_(weight) {}

  template <typename T>
  bool operator()(const T* t, const T* log_amp, const T* y, T* r) const {
    using std::exp;
    using std::log;
    const T d = (phi_ - phi_min_) + exp(t[0]);
    r[0] = (log_amp[0] + y[0] * log(d) - log_V_) * w_;
    return true;
  }

  const double phi_, phi_min_, log_V_, w_;
};

}  // namespace sj::fit::detail
