// Iterative rattler removal over the force-bearing contact graph (rattlers.hpp).
#include "common/dem/rattlers.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

#include "common/dem/contact_law.hpp"

namespace sj::dem {
namespace {

// Rows' pairs, in the half list's layout (row i's partners at partner[start[i] .. start[i+1])).
struct PairRows {
  const int32_t* start;
  const int32_t* partner;
};

// The near list, while it needs no prune, holds every pair within sigma_ij + near_skin and so
// every contact, in fewer pairs than the outer list (86% at 64000 disks, phi = 0.84); the outer
// list otherwise (after moves the near list has not been pruned for).
PairRows pairs_holding_every_contact(const Dynamics& d) {
  if (d.list.near_start.size() == d.s.size() + 1 && !needs_prune(d.list, d.s.strain))
    return {d.list.near_start.data(), d.list.near_partner.data()};
  return {d.list.row_start.data(), d.list.partner.data()};
}

// A contact bears force when its normal force k_n delta - eta_n v_n is positive. The geometry is
// copied out of the Dynamics so that the stores of the pair lists do not make the compiler load
// it again for every pair.
struct ForceBearing {
  ForceInput in;
  LeesEdwardsBox box;
  double gamma_dot, k_n, eta_n;

  explicit ForceBearing(const Dynamics& d)
      : in(force_input(d)),
        box(d.box),
        gamma_dot(d.gamma_dot),
        k_n(d.params.k_n),
        eta_n(d.params.eta_n) {}

  bool operator()(int64_t i, int64_t j) const {
    double dx = in.x[i] - in.x[j], dy = in.y[i] - in.y[j];
    box.minimum_image(dx, dy);
    const double sigma_ij = 0.5 * (in.diameter[i] + in.diameter[j]);
    const double r2 = dx * dx + dy * dy;
    if (r2 >= sigma_ij * sigma_ij) return false;
    const double dist = std::sqrt(r2);
    const double v_n =
        ((in.vx[i] - in.vx[j] + gamma_dot * dy) * dx + (in.vy[i] - in.vy[j]) * dy) / dist;
    return normal_force(sigma_ij - dist, v_n, k_n, eta_n) > 0.0;
  }
};

}  // namespace

RattlerFreeContacts rattler_free_contacts(const Dynamics& d) {
  const int64_t n = int64_t(d.s.size());
  const PairRows rows = pairs_holding_every_contact(d);
  // The distance tests are the cost: each part's rows on its thread (the list's parts), each
  // part's force-bearing pairs compacted in row order, so the parts in turn list them as one
  // serial pass would.
  const int parts =
      d.list.part_bounds.size() == size_t(d.list.partitions) + 1 && d.list.part_bounds.back() == n
          ? d.list.partitions
          : 1;
  std::vector<std::vector<int32_t>> part_a(parts), part_b(parts);
  run_parts(d.team.get(), parts, [&](int t) {
    const ForceBearing bearing(d);
    const PairRows p = rows;
    const RowRange r = parts > 1 ? d.list.part(t) : RowRange{0, n};
    std::vector<int32_t>& va = part_a[t];
    std::vector<int32_t>& vb = part_b[t];
    va.resize(size_t(p.start[r.end] - p.start[r.begin]));
    vb.resize(va.size());
    int32_t* __restrict a = va.data();
    int32_t* __restrict b = vb.data();
    size_t m = 0;
    for (int64_t i = r.begin; i < r.end; ++i) {
      for (int32_t k = p.start[i]; k < p.start[i + 1]; ++k) {
        const int32_t j = p.partner[k];
        a[m] = int32_t(i);  // written always, kept when it bears: no branch to mispredict
        b[m] = j;
        m += bearing(i, j);
      }
    }
    va.resize(m);
    vb.resize(m);
  });
  std::vector<int32_t> degree(n, 0);
  size_t pairs = 0;
  for (int t = 0; t < parts; ++t) {
    for (size_t c = 0; c < part_a[t].size(); ++c) {
      ++degree[part_a[t][c]];
      ++degree[part_b[t][c]];
    }
    pairs += part_a[t].size();
  }
  std::vector<int32_t> start(n + 1, 0), adj(2 * pairs);
  for (int64_t i = 0; i < n; ++i) start[i + 1] = start[i] + degree[i];
  std::vector<int32_t> fill(start.begin(), start.end() - 1);
  for (int t = 0; t < parts; ++t) {
    for (size_t c = 0; c < part_a[t].size(); ++c) {
      const int32_t i = part_a[t][c], j = part_b[t][c];
      adj[fill[i]++] = j;
      adj[fill[j]++] = i;
    }
  }
  std::vector<char> removed(n, 0);
  std::vector<int32_t> queue;
  for (int64_t i = 0; i < n; ++i) {
    if (degree[i] < kMinLoadBearingContacts) {
      removed[i] = 1;
      queue.push_back(int32_t(i));
    }
  }
  for (size_t q = 0; q < queue.size(); ++q) {
    const int32_t i = queue[q];
    for (int32_t e = start[i]; e < start[i + 1]; ++e) {
      const int32_t j = adj[e];
      if (!removed[j] && --degree[j] < kMinLoadBearingContacts) {
        removed[j] = 1;
        queue.push_back(j);
      }
    }
  }
  int64_t contacts = 0;
  for (int t = 0; t < parts; ++t) {
    for (size_t c = 0; c < part_a[t].size(); ++c)
      contacts += !removed[part_a[t][c]] && !removed[part_b[t][c]];
  }
  RattlerFreeContacts out;
  out.remaining = n - int64_t(queue.size());
  if (out.remaining > 0) out.z_nr = 2.0 * double(contacts) / double(out.remaining);
  return out;
}

}  // namespace sj::dem
