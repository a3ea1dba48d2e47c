// The model entries of the registry (one .cpp each) and helpers they share. Each fitter takes the
// points already inside the window and validated, picks the ones it can use, finds its own start
// and returns a FitResult.
#pragma once
#include <string>
#include <vector>

#include "common/fit/fit.hpp"
#include "common/fit/registry.hpp"

namespace sj::fit::detail {

ModelInfo jammed_fraction_model();
ModelInfo scaling_model();
ModelInfo frictional_model();

// Box side L of a point from (phi, N) with the four species 0.7, 0.8, 0.9, 1.0 in equal numbers:
// L^2 = N (pi/4) <sigma^2> / phi (spec/model.md "System").
double box_side(double phi, long long N);

// Median of a non-empty list (by value: it is sorted).
double median(std::vector<double> v);

// "%.6g" of a number, for messages.
std::string fmt(double v);

}  // namespace sj::fit::detail
