// The stability of a fit: the fit repeated on narrowed windows (the model's ScanFn) with the rule
// that flags it unstable, and shared window builders for the models' scans.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "common/fit/registry.hpp"

namespace sj::fit::detail {

// How far a watched parameter may move: a narrowed fit k differs from the full fit 0 by
// d = |v_k - v_0|; for nested data sets the difference has the standard error
// s = sqrt(max(e_k^2 - e_0^2, (e_0 / 2)^2)) (the floor keeps two nearly equal windows from
// flagging noise). Unstable when d > kMoveSigmas * s for any watched parameter and converged k.
// Only converged, judged windows count (ScanWindow::judged): at least kMinJudgedPhis distinct phi,
// and for scaling kMinJudgedRates rates (kMinJudgedRatesCorrected with corrections to scaling,
// whose c_S, c_P, omega live on the rate axis).
constexpr double kMoveSigmas = 3.0;
constexpr size_t kMinJudgedPhis = 5;
constexpr size_t kMinJudgedRates = 3;
constexpr size_t kMinJudgedRatesCorrected = 5;

// Runs the scan of `m` on `window` and stores it in full.stability (full first).
void add_stability(const std::vector<Point>& window, const FitOptions& o, const ModelInfo& m,
                   FitResult& full);

// Windows |phi - centre| <= f * h for f in 75%, 50%, with h the largest |phi - centre| of the
// points (labels "phi: 75% of the half-width around phi_J = ...").
std::vector<ScanWindow> phi_windows(const std::vector<Point>& pts, double centre);

// A value of a fitted parameter by name (NaN when absent).
double param_value(const FitResult& r, const std::string& name);

}  // namespace sj::fit::detail
