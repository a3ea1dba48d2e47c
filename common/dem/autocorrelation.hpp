// Effective number of independent samples in a correlated series (docs/quasi_static.md "Jammed
// fraction"): n / (2 tau_int), tau_int the integrated autocorrelation time.
#pragma once
#include <optional>
#include <vector>

namespace sj::dem {

// tau_int = 1/2 + sum_{t >= 1} rho(t), summed up to the first window W >= 5 tau_int(W) (Sokal's
// automatic windowing; Madras & Sokal, J. Stat. Phys. 50, 109 (1988)). 1/2 for an uncorrelated
// series; nullopt for fewer than 4 values or a constant series (no correlation can be measured).
std::optional<double> integrated_autocorrelation_time(const std::vector<double>& x);

// n / (2 max tau_int) over the series that have one, clamped to [1, n]; n when none has (all
// constant: nothing to decorrelate), 0 for an empty series.
double effective_samples(const std::vector<std::vector<double>>& series);

}  // namespace sj::dem
