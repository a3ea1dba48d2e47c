// The /series group: one (rows,) f64 dataset per SeriesRow column, so h5dump and h5py show each
// column by name (docs/hdf5.md "/series").
#pragma once
#include <vector>

#include "common/dem/run.hpp"
#include "common/h5/h5_handle.hpp"

namespace sj::h5 {

void write_series_group(Group& root, const std::vector<dem::SeriesRow>& series);
std::vector<dem::SeriesRow> read_series_group(const Group& root);

}  // namespace sj::h5
