// BlobStore: result and checkpoint HDF5 files under the data directory, kept as opaque bytes
// (the server never reads HDF5). Writes go to a temporary name, are fsynced, renamed into place,
// and the directory is fsynced, so a file the database refers to survives a power cut.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace sj::server {

class BlobStore {
 public:
  // Creates dir/results and dir/checkpoints and removes the temporaries ("*.tmp") that a crash
  // in the middle of a write left behind: no committed state ever refers to one. Throws
  // StoreError naming the directory when it cannot be written (a read-only mount).
  explicit BlobStore(std::string dir);

  // A worker's uploaded result waits under its lease token until complete() commits it.
  void stage_result(int64_t id, const std::string& token, const std::string& bytes);
  bool has_staged_result(int64_t id, const std::string& token) const;
  // Renames the staged file into place and fsyncs the directory: once it returns, the result
  // is durable, and the database commit that marks the job done may follow.
  void commit_result(int64_t id, const std::string& token);
  std::optional<std::string> read_result(int64_t id) const;
  std::string result_path(int64_t id) const;

  void put_checkpoint(int64_t id, const std::string& bytes);
  std::optional<std::string> read_checkpoint(int64_t id) const;
  bool has_checkpoint(int64_t id) const;
  void drop_checkpoint(int64_t id);

  // Removes staged results ("job-ID.TOKEN.part") for which `live(id, token)` is false (a lease
  // that expired or a job finished by another worker). Returns how many went.
  int remove_staged_unless(const std::function<bool(int64_t, const std::string&)>& live);
  // How many temporaries the constructor removed (for the start-up log line).
  int removed_at_start() const { return removed_at_start_; }

 private:
  std::string staged_path(int64_t id, const std::string& token) const;
  std::string dir_;
  int removed_at_start_ = 0;
};

}  // namespace sj::server
