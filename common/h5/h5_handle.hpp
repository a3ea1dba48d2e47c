// RAII wrappers over the HDF5 C API: File, Group (a file's root is a Group) and typed dataset and
// attribute access. Every failure throws H5Error naming the object. hdf5.h stays in the .cpp.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/h5/h5_error.hpp"

namespace sj::h5 {

// hid_t is int64_t in HDF5 >= 1.10 (checked in h5_handle.cpp); keeping the alias here keeps
// hdf5.h out of every other file (architecture.md rule 5).
using Hid = int64_t;

// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
 public:
  Handle() = default;
  Handle(Hid id, std::string name);
  Handle(Handle&& o) noexcept;
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle();

  Hid id() const { return id_; }
  const std::string& name() const { return name_; }  // "file.h5:/config/position", for errors

 private:
  void close() noexcept;
  Hid id_ = -1;
  std::string name_;
};

enum class ValueClass { kFloat, kInteger, kString, kOther };

// Element data of a dataset, with its shape (rank 1 or 2 in our layout).
template <typename T>
struct Array {
  std::vector<uint64_t> dims;
  std::vector<T> data;  // row-major
};

class Group {
 public:
  explicit Group(Handle h) : h_(std::move(h)) {}
  const std::string& name() const { return h_.name(); }

  Group create_group(const std::string& child);
  Group open_group(const std::string& child) const;
  bool has(const std::string& child) const;       // a link of that name exists
  std::vector<std::string> member_names() const;  // sorted by name
  bool is_dataset(const std::string& child) const;

  // Datasets: row-major data, dims of rank 1 or 2; size must equal the product of dims.
  void write_f64(const std::string& child,
                 const std::vector<double>& data,
                 const std::vector<uint64_t>& dims);
  void write_i64(const std::string& child,
                 const std::vector<int64_t>& data,
                 const std::vector<uint64_t>& dims);
  // Reads check the stored element class (float for f64, integer for i64) and the rank.
  Array<double> read_f64(const std::string& child, int rank) const;
  Array<int64_t> read_i64(const std::string& child, int rank) const;
  ValueClass dataset_class(const std::string& child) const;
  std::vector<uint64_t> dataset_dims(const std::string& child) const;

  // Scalar attributes on this group, or on a dataset member when `dataset` is given.
  void set_attr(const std::string& key, double v, const std::string& dataset = "");
  void set_attr(const std::string& key, int64_t v, const std::string& dataset = "");
  void set_attr(const std::string& key, const std::string& v, const std::string& dataset = "");
  bool has_attr(const std::string& key, const std::string& dataset = "") const;
  double attr_f64(const std::string& key, const std::string& dataset = "") const;
  int64_t attr_i64(const std::string& key, const std::string& dataset = "") const;
  std::string attr_string(const std::string& key, const std::string& dataset = "") const;
  ValueClass attr_class(const std::string& key, const std::string& dataset = "") const;
  std::vector<std::string> attr_names(const std::string& dataset = "") const;  // sorted

 protected:
  Handle h_;
};

// A file is its root group. Objects are created without modification times, so the same
// content gives the same bytes (determinism of results).
class File : public Group {
 public:
  static File create(const std::string& path);     // truncates an existing file
  static File open_read(const std::string& path);  // read-only
  void flush();
  const std::string& path() const { return path_; }

 private:
  File(Handle h, std::string path) : Group(std::move(h)), path_(std::move(path)) {}
  std::string path_;
};

}  // namespace sj::h5
