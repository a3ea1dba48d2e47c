// Carry-over, import and export of the per-pair tangential history.
#include "common/dem/contact_history.hpp"

#include <algorithm>
#include <cmath>

#include "common/dem/contact_law.hpp"

namespace sj::dem {

std::vector<double> near_to_outer(const NeighborList& list,
                                  const std::vector<double>& near_values) {
  std::vector<double> out(list.pairs(), 0.0);
  for (size_t q = 0; q < list.near_slot.size(); ++q) out[list.near_slot[q]] = near_values[q];
  return out;
}

std::vector<double> outer_to_near(const NeighborList& list,
                                  const std::vector<double>& outer_values) {
  std::vector<double> out(list.near_slot.size());
  for (size_t q = 0; q < out.size(); ++q) out[q] = outer_values[list.near_slot[q]];
  return out;
}

void carry_pair_values(const std::vector<int32_t>& old_start,
                       const std::vector<int32_t>& old_partner, const NeighborList& now,
                       std::initializer_list<std::vector<double>*> values) {
  // For each pair of the new list, its index in the old one (-1: new pair).
  std::vector<int32_t> from(now.pairs(), -1);
  const int64_t n = int64_t(now.row_start.size()) - 1;
  for (int64_t i = 0; i < n; ++i) {
    int32_t a = old_start[i];
    const int32_t a_end = old_start[i + 1];
    for (int32_t b = now.row_start[i]; b < now.row_start[i + 1]; ++b) {
      while (a < a_end && old_partner[a] < now.partner[b]) ++a;
      if (a == a_end) break;
      if (old_partner[a] == now.partner[b]) from[b] = a;
    }
  }
  std::vector<double> carried;
  for (std::vector<double>* v : values) {
    carried.assign(now.pairs(), 0.0);
    for (size_t b = 0; b < from.size(); ++b) {
      if (from[b] >= 0) carried[b] = (*v)[from[b]];
    }
    v->swap(carried);
  }
}

void import_contacts(const std::vector<TangentialContact>& contacts, const std::vector<int64_t>& id,
                     const NeighborList& list, std::vector<double>& ut) {
  ut.assign(list.pairs(), 0.0);
  std::vector<int64_t> slot(id.size());
  for (size_t k = 0; k < id.size(); ++k) slot[id[k]] = int64_t(k);
  for (const auto& c : contacts) {
    const int64_t a = slot[c.i], b = slot[c.j];
    const int64_t row = std::min(a, b), col = std::max(a, b);
    const auto first = list.partner.begin() + list.row_start[row];
    const auto last = list.partner.begin() + list.row_start[row + 1];
    const auto it = std::lower_bound(first, last, int32_t(col));
    if (it != last && *it == col) ut[it - list.partner.begin()] = c.u_t;
  }
}

std::vector<TangentialContact> export_contacts(const std::vector<double>& ut,
                                               const std::vector<int64_t>& id,
                                               const NeighborList& list) {
  std::vector<TangentialContact> out;
  const int64_t n = int64_t(list.row_start.size()) - 1;
  for (int64_t i = 0; i < n; ++i) {
    for (int32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      if (ut[k] == 0.0) continue;
      const int64_t a = id[i], b = id[list.partner[k]];
      out.push_back({std::min(a, b), std::max(a, b), ut[k]});
    }
  }
  std::sort(out.begin(), out.end(), [](const TangentialContact& l, const TangentialContact& r) {
    return l.i != r.i ? l.i < r.i : l.j < r.j;
  });
  return out;
}

void affine_history(const double* x, const double* y, const double* diameter, int64_t n,
                    const LeesEdwardsBox& box, const ContactParams& p, double dgamma,
                    const NeighborList& list, std::vector<double>& ut) {
  for (int64_t i = 0; i < n; ++i) {
    for (int32_t k = list.row_start[i]; k < list.row_start[i + 1]; ++k) {
      const int64_t j = list.partner[k];
      double dx = x[i] - x[j], dy = y[i] - y[j];
      box.minimum_image(dx, dy);
      const double sigma_ij = 0.5 * (diameter[i] + diameter[j]);
      const double dist = std::sqrt(dx * dx + dy * dy);
      if (dist >= sigma_ij) continue;
      // Slip of i relative to j along t_ij = (-n_y, n_x) from the affine move (dgamma y_ij, 0).
      const double du = dgamma * dy * (-dy / dist);
      const double f_n = p.k_n * (sigma_ij - dist);
      ut[k] = tangential_force(ut[k], du, du, f_n, p.k_t, 0.0, p.mu).u_next;
    }
  }
}

}  // namespace sj::dem
