// Steady-state means with error bars that account for time correlation: Flyvbjerg-Petersen
// blocking over the series of block means (docs/engine.md "Error bars").
#pragma once
#include <vector>

#include "common/dem/run.hpp"

namespace sj::dem {

// Mean of `values` and its standard error. The series is repeatedly halved by averaging
// neighbours; at each level the naive error sqrt(var/(n-1)) grows while blocks are shorter than
// the correlation time and then levels off. The reported error is the first level whose next two
// levels do not exceed it by more than their own statistical uncertainty (err_reliable = true);
// without such a plateau (too few or too correlated values) it is the largest error over levels
// with at least 4 blocks, and err_reliable = false.
Estimate blocking_estimate(const std::vector<double>& values);

// Covariance of the means of two series of one run (S and P of the same blocks): their correlation
// coefficient at the coarser of the two blocking levels, times the two errors. 0 when either
// error is 0 or a series is constant at that level.
double blocking_covariance(const std::vector<double>& a, const std::vector<double>& b,
                           const Estimate& ea, const Estimate& eb);

}  // namespace sj::dem
