// The /config group (spec/interfaces.md "HDF5 layout"): one SystemState, written as given and
// read back with every shape, range and finiteness check, naming the offending dataset.
#pragma once
#include "common/dem/state.hpp"
#include "common/h5/h5_handle.hpp"

namespace sj::h5 {

void write_config_group(Group& root, const dem::SystemState& state);
dem::SystemState read_config_group(const Group& root);

}  // namespace sj::h5
