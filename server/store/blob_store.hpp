// BlobStore: result and checkpoint HDF5 files under the data directory, kept as opaque bytes
// (the server never reads HDF5). Writes go to a temporary name and are renamed into place.
#pragma once
#include <cstdint>
#include <optional>
#include <string>

namespace sj::server {

class BlobStore {
 public:
  explicit BlobStore(std::string dir);  // creates dir/results and dir/checkpoints

  // A worker's uploaded result waits under its lease token until complete() commits it.
  void stage_result(int64_t id, const std::string& token, const std::string& bytes);
  bool has_staged_result(int64_t id, const std::string& token) const;
  void commit_result(int64_t id, const std::string& token);
  std::optional<std::string> read_result(int64_t id) const;
  std::string result_path(int64_t id) const;

  void put_checkpoint(int64_t id, const std::string& bytes);
  std::optional<std::string> read_checkpoint(int64_t id) const;
  bool has_checkpoint(int64_t id) const;
  void drop_checkpoint(int64_t id);

 private:
  std::string staged_path(int64_t id, const std::string& token) const;
  std::string dir_;
};

}  // namespace sj::server
