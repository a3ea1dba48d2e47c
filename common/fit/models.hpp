// The three model fitters behind fit() (one .cpp each). Each takes the points already inside the
// window and validated, picks the ones it can use, finds its own start and returns a FitResult.
#pragma once
#include <string>
#include <vector>

#include "common/fit/fit.hpp"

namespace sj::fit::detail {

FitResult fit_jammed_fraction(const std::vector<Point>& points, const FitOptions& options);
FitResult fit_scaling(const std::vector<Point>& points, const FitOptions& options);
FitResult fit_frictional(const std::vector<Point>& points, const FitOptions& options);

// Box side L of a point from (phi, N) with the four species 0.7, 0.8, 0.9, 1.0 in equal numbers:
// L^2 = N (pi/4) <sigma^2> / phi (spec/model.md "System").
double box_side(double phi, long long N);

// Median of a non-empty list (by value: it is sorted).
double median(std::vector<double> v);

// "%.6g" of a number, for messages.
std::string fmt(double v);

}  // namespace sj::fit::detail
