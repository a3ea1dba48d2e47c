// Flattens an HDF5 file into {"/group/dataset" or "/group@attr" -> exact bytes} so two results can
// be compared bitwise, object by object, with readable differences.
#pragma once
#include <cstring>
#include <map>
#include <string>

#include "common/h5/h5_handle.hpp"

namespace sj::runner_test {

template <typename T>
std::string bytes_of(const std::vector<T>& v) {
  std::string b(v.size() * sizeof(T), '\0');
  if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
  return b;
}

inline void flatten_group(const h5::Group& g,
                          const std::string& prefix,
                          std::map<std::string, std::string>& out) {
  using h5::ValueClass;
  auto flatten_attrs = [&](const std::string& dataset, const std::string& at) {
    for (const auto& key : g.attr_names(dataset)) {
      const std::string name = at + "@" + key;
      switch (g.attr_class(key, dataset)) {
        case ValueClass::kFloat:
          out[name] = bytes_of(std::vector<double>{g.attr_f64(key, dataset)});
          break;
        case ValueClass::kInteger:
          out[name] = bytes_of(std::vector<int64_t>{g.attr_i64(key, dataset)});
          break;
        case ValueClass::kString:
          out[name] = "str:" + g.attr_string(key, dataset);
          break;
        default:
          out[name] = "<other>";
      }
    }
  };
  flatten_attrs("", prefix.empty() ? "/" : prefix);
  for (const auto& child : g.member_names()) {
    const std::string path = prefix + "/" + child;
    if (!g.is_dataset(child)) {
      flatten_group(g.open_group(child), path, out);
      continue;
    }
    const int rank = int(g.dataset_dims(child).size());
    std::string dims;
    for (auto d : g.dataset_dims(child)) dims += std::to_string(d) + ",";
    if (g.dataset_class(child) == ValueClass::kInteger)
      out[path] = dims + "i:" + bytes_of(g.read_i64(child, rank).data);
    else
      out[path] = dims + "f:" + bytes_of(g.read_f64(child, rank).data);
    flatten_attrs(child, path);
  }
}

inline std::map<std::string, std::string> flatten_h5(const std::string& file) {
  std::map<std::string, std::string> out;
  flatten_group(h5::File::open_read(file), "", out);
  return out;
}

// Drops what says when, where and how a result was computed rather than what it is: the wall
// time and the /provenance group (times, host, threads). Reproducibility compares the rest.
inline void erase_run_context(std::map<std::string, std::string>& flat) {
  flat.erase("/result@wall_seconds");
  for (auto it = flat.begin(); it != flat.end();)
    it = it->first.rfind("/provenance", 0) == 0 ? flat.erase(it) : std::next(it);
}

}  // namespace sj::runner_test
