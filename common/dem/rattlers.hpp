// Contact number without rattlers (docs/engine.md "Contact number"): disks with fewer than 3
// force-bearing contacts carry no load and are removed, iteratively (a removal can leave a
// neighbour with too few); z_nr is the mean contact number of the disks that remain.
#pragma once
#include <cstdint>

#include "common/dem/working_set.hpp"

namespace sj::dem {

inline constexpr int kMinLoadBearingContacts = 3;  // d + 1 in two dimensions

struct RattlerFreeContacts {
  double z_nr = 0;         // 2 * contacts among the remaining disks / remaining disks (0 if none)
  int64_t remaining = 0;   // disks left after removing rattlers
};

// From the last force evaluation's geometry and velocities: a contact bears force when its normal
// force k_n delta - eta_n v_n is positive (the cut at zero counts as no contact).
RattlerFreeContacts rattler_free_contacts(const Dynamics& d);

}  // namespace sj::dem
