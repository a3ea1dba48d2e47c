// The /config group (spec/interfaces.md "HDF5 layout"): one SystemState, written as given and
// read back with every shape, range and finiteness check, naming the offending dataset.
#pragma once
#include "common/dem/state.hpp"
#include "common/h5/h5_handle.hpp"

namespace sj::h5 {

void write_config_group(Group& root, const dem::SystemState& state);
// Tangential history as `<prefix>pair` (M,2) i64 and `<prefix>ut` (M) f64, plus `suffix`
// ("contact_pair", "contact_ut" in /config; "_after" variants in /forces). Nothing when empty.
void write_contacts(Group& g, const std::vector<dem::TangentialContact>& contacts,
                    const std::string& suffix = "");
dem::SystemState read_config_group(const Group& root);

}  // namespace sj::h5
