// /config writer and validating reader. Validation happens here, once, at the file boundary, so
// the engine can trust an --init state as it trusts its own packings (architecture.md rule 5).
#include "common/h5/config_io.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

namespace sj::h5 {
namespace {

std::vector<double> interleave(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> out(2 * a.size());
  for (size_t i = 0; i < a.size(); ++i) {
    out[2 * i] = a[i];
    out[2 * i + 1] = b[i];
  }
  return out;
}

std::string where(const Group& g, const std::string& child, size_t row) {
  return g.name() + "/" + child + " row " + std::to_string(row);
}

// Reads a (N,2) or (N) f64 dataset, checking the leading dimension and finiteness. The shape is
// checked before the data are read: a file that declares a huge dataset costs nothing to refuse.
std::vector<double> read_per_disk(const Group& g, const std::string& child, uint64_t n, int rank) {
  const std::vector<uint64_t> dims = g.dataset_dims(child);
  if (int(dims.size()) == rank && (dims[0] != n || (rank == 2 && dims[1] != 2))) {
    char shapes[160];
    if (rank == 2)
      std::snprintf(shapes, sizeof shapes, " must have shape (%llu,2), found (%llu,%llu)",
                    (unsigned long long)n, (unsigned long long)dims[0],
                    (unsigned long long)dims[1]);
    else
      std::snprintf(shapes, sizeof shapes, " must have shape (%llu), found (%llu)",
                    (unsigned long long)n, (unsigned long long)dims[0]);
    throw H5Error("dataset " + g.name() + "/" + child + shapes);
  }
  Array<double> a = g.read_f64(child, rank);  // checks the class and the rank
  for (size_t k = 0; k < a.data.size(); ++k) {
    if (!std::isfinite(a.data[k]))
      throw H5Error("dataset " + where(g, child, k / size_t(rank)) + " holds a non-finite value");
  }
  return std::move(a.data);
}

double finite_attr(const Group& g, const std::string& key) {
  double v = g.attr_f64(key);
  if (!std::isfinite(v)) throw H5Error("attribute " + g.name() + "@" + key + " must be finite");
  return v;
}

void read_contacts(const Group& g, dem::SystemState& s) {
  const bool has_pair = g.has("contact_pair"), has_ut = g.has("contact_ut");
  if (!has_pair && !has_ut) return;
  if (has_pair != has_ut)
    throw H5Error("group " + g.name() + " must hold both contact_pair and contact_ut, or neither");
  Array<int64_t> pair = g.read_i64("contact_pair", 2);
  if (pair.dims[1] != 2)
    throw H5Error("dataset " + g.name() + "/contact_pair must have shape (M,2), found (" +
                  std::to_string(pair.dims[0]) + "," + std::to_string(pair.dims[1]) + ")");
  const uint64_t m = pair.dims[0];
  std::vector<double> ut = read_per_disk(g, "contact_ut", m, 1);
  const int64_t n = int64_t(s.size());
  std::set<std::pair<int64_t, int64_t>> seen;
  s.contacts.reserve(m);
  for (uint64_t k = 0; k < m; ++k) {
    int64_t i = pair.data[2 * k], j = pair.data[2 * k + 1];
    if (!(0 <= i && i < j && j < n))
      throw H5Error("dataset " + g.name() + "/contact_pair row " + std::to_string(k) + " is (" +
                    std::to_string(i) + "," + std::to_string(j) +
                    "); pairs must have 0 <= i < j < N = " + std::to_string(n));
    if (!seen.insert({i, j}).second)
      throw H5Error("dataset " + g.name() + "/contact_pair row " + std::to_string(k) +
                    " repeats the pair (" + std::to_string(i) + "," + std::to_string(j) + ")");
    s.contacts.push_back({i, j, ut[k]});
  }
}

}  // namespace

void write_config_group(Group& root, const dem::SystemState& s) {
  const uint64_t n = s.size();
  for (const auto* v : {&s.y, &s.px, &s.py, &s.omega, &s.diameter})
    if (v->size() != n)
      throw H5Error("internal: state written to " + root.name() +
                    "/config has per-disk arrays of "
                    "different lengths");
  Group g = root.create_group("config");
  g.set_attr("N", int64_t(n));
  g.set_attr("L", s.L);
  g.set_attr("strain", s.strain);
  g.set_attr("time", s.time);
  g.write_f64("position", interleave(s.x, s.y), {n, 2});
  g.write_f64("velocity", interleave(s.px, s.py), {n, 2});
  g.write_f64("omega", s.omega, {n});
  g.write_f64("diameter", s.diameter, {n});
  write_contacts(g, s.contacts);  // optional datasets: only frictional states carry history
}

void write_contacts(Group& g, const std::vector<dem::TangentialContact>& contacts,
                    const std::string& suffix) {
  if (contacts.empty()) return;
  const uint64_t m = contacts.size();
  std::vector<int64_t> pair(2 * m);
  std::vector<double> ut(m);
  for (uint64_t k = 0; k < m; ++k) {
    pair[2 * k] = contacts[k].i;
    pair[2 * k + 1] = contacts[k].j;
    ut[k] = contacts[k].u_t;
  }
  g.write_i64("contact_pair" + suffix, pair, {m, 2});
  g.write_f64("contact_ut" + suffix, ut, {m});
}

dem::SystemState read_config_group(const Group& root) {
  Group g = root.open_group("config");
  dem::SystemState s;
  const int64_t n = g.attr_i64("N");
  if (n < 2) throw H5Error("attribute " + g.name() + "@N must be >= 2, found " + std::to_string(n));
  s.L = finite_attr(g, "L");
  if (!(s.L > 0)) throw H5Error("attribute " + g.name() + "@L must be > 0");
  s.strain = finite_attr(g, "strain");
  s.time = finite_attr(g, "time");

  const uint64_t un = uint64_t(n);
  std::vector<double> pos = read_per_disk(g, "position", un, 2);
  std::vector<double> vel = read_per_disk(g, "velocity", un, 2);
  s.omega = read_per_disk(g, "omega", un, 1);
  s.diameter = read_per_disk(g, "diameter", un, 1);
  s.x.resize(un);
  s.y.resize(un);
  s.px.resize(un);
  s.py.resize(un);
  for (uint64_t i = 0; i < un; ++i) {
    s.x[i] = pos[2 * i];
    s.y[i] = pos[2 * i + 1];
    s.px[i] = vel[2 * i];
    s.py[i] = vel[2 * i + 1];
    // No silent wrapping: a position outside the box means the file is not what it claims.
    if (!(s.x[i] >= 0 && s.x[i] < s.L && s.y[i] >= 0 && s.y[i] < s.L)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, " is (%.17g, %.17g), outside [0, L) with L = %.17g", s.x[i],
                    s.y[i], s.L);
      throw H5Error("dataset " + where(g, "position", i) + buf);
    }
    if (!(s.diameter[i] > 0)) throw H5Error("dataset " + where(g, "diameter", i) + " must be > 0");
  }
  read_contacts(g, s);
  return s;
}

}  // namespace sj::h5
