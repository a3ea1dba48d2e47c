// Tangential history bookkeeping of the frictional path (docs/friction.md "History"): the per
// listed-pair array follows the list through rebuilds and re-sorts by exact copy.
#pragma once
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "common/dem/box.hpp"
#include "common/dem/contact_params.hpp"
#include "common/dem/neighbor_list.hpp"
#include "common/dem/state.hpp"

namespace sj::dem {

// The engine keeps per-pair values in near-list order (the force kernel reads a block's stretch
// in place); list work finds pairs by (i, j) in the outer list. Near-ordered values in outer order
// (0 for outer pairs outside the near list), and back.
std::vector<double> near_to_outer(const NeighborList& list, const std::vector<double>& near_values);
std::vector<double> outer_to_near(const NeighborList& list,
                                  const std::vector<double>& outer_values);

// Per-pair values (history, slip velocity) aligned with `now` from values aligned with an earlier
// list of the same storage order, in place. Both lists have sorted rows, so one merge per row; a
// pair absent from the new list cannot be in contact (the list covers every pair within reach), so
// dropping it loses nothing; new pairs start at 0.
void carry_pair_values(const std::vector<int32_t>& old_start,
                       const std::vector<int32_t>& old_partner, const NeighborList& now,
                       std::initializer_list<std::vector<double>*> values);

// History per listed pair from contacts in original ids (`id`: storage -> original). u_t is a
// scalar along t_ij that does not change when the pair's labels are swapped (n and t both flip,
// and so does "force on i"), so the storage order of the pair does not matter. Contacts of pairs
// not in the list are out of contact and dropped.
void import_contacts(const std::vector<TangentialContact>& contacts, const std::vector<int64_t>& id,
                     const NeighborList& list, std::vector<double>& ut);

// Contacts in original ids (i < j), sorted; pairs with u_t == 0 are left out, which is exact
// because a new contact starts at 0.
std::vector<TangentialContact> export_contacts(const std::vector<double>& ut,
                                               const std::vector<int64_t>& id,
                                               const NeighborList& list);

// The tangential part of an affine shear step x += dgamma y (QS): each contact's slip advances by
// dgamma y_ij t_x under the stick rule with the elastic forces (no dashpot: the step has no time).
void affine_history(const double* x, const double* y, const double* diameter, int64_t n,
                    const LeesEdwardsBox& box, const ContactParams& p, double dgamma,
                    const NeighborList& list, std::vector<double>& ut);

}  // namespace sj::dem
