// Iterative rattler removal over the force-bearing contact graph (rattlers.hpp).
#include "common/dem/rattlers.hpp"

#include <cmath>
#include <vector>

#include "common/dem/contact_law.hpp"

namespace sj::dem {

RattlerFreeContacts rattler_free_contacts(const Dynamics& d) {
  const int64_t n = int64_t(d.s.size());
  const double* x = d.s.x.data();
  const double* y = d.s.y.data();
  const double* dia = d.s.diameter.data();
  const double* vx = d.vx_pred.data();
  const double* vy = d.vy_pred.data();
  std::vector<int32_t> a, b;  // force-bearing pairs
  for (int64_t i = 0; i < n; ++i) {
    for (int32_t k = d.list.row_start[i]; k < d.list.row_start[i + 1]; ++k) {
      const int64_t j = d.list.partner[k];
      double dx = x[i] - x[j], dy = y[i] - y[j];
      d.box.minimum_image(dx, dy);
      const double sigma_ij = 0.5 * (dia[i] + dia[j]);
      const double r2 = dx * dx + dy * dy;
      if (r2 >= sigma_ij * sigma_ij) continue;
      const double dist = std::sqrt(r2);
      const double v_n = ((vx[i] - vx[j] + d.gamma_dot * dy) * dx + (vy[i] - vy[j]) * dy) / dist;
      if (normal_force(sigma_ij - dist, v_n, d.params.k_n, d.params.eta_n) <= 0.0) continue;
      a.push_back(int32_t(i));
      b.push_back(int32_t(j));
    }
  }
  std::vector<int32_t> degree(n, 0), start(n + 1, 0), adj(2 * a.size());
  for (size_t c = 0; c < a.size(); ++c) {
    ++degree[a[c]];
    ++degree[b[c]];
  }
  for (int64_t i = 0; i < n; ++i) start[i + 1] = start[i] + degree[i];
  std::vector<int32_t> fill(start.begin(), start.end() - 1);
  for (size_t c = 0; c < a.size(); ++c) {
    adj[fill[a[c]]++] = b[c];
    adj[fill[b[c]]++] = a[c];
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
  for (size_t c = 0; c < a.size(); ++c) contacts += !removed[a[c]] && !removed[b[c]];
  RattlerFreeContacts out;
  out.remaining = n - int64_t(queue.size());
  if (out.remaining > 0) out.z_nr = 2.0 * double(contacts) / double(out.remaining);
  return out;
}

}  // namespace sj::dem
