// Files under <data>/results and <data>/checkpoints; atomic replace by write-then-rename.
#include "server/store/blob_store.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "server/store/store_error.hpp"

namespace sj::server {
namespace fs = std::filesystem;
namespace {

void write_atomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.flush();
    if (!out) throw StoreError("cannot write " + tmp);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw StoreError("cannot rename " + tmp + ": " + ec.message());
}

std::optional<std::string> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

BlobStore::BlobStore(std::string dir) : dir_(std::move(dir)) {
  fs::create_directories(dir_ + "/results");
  fs::create_directories(dir_ + "/checkpoints");
}

std::string BlobStore::result_path(int64_t id) const {
  return dir_ + "/results/job-" + std::to_string(id) + ".h5";
}

std::string BlobStore::staged_path(int64_t id, const std::string& token) const {
  // The token is server-made hex, so it is safe in a file name.
  return dir_ + "/results/job-" + std::to_string(id) + "." + token + ".part";
}

void BlobStore::stage_result(int64_t id, const std::string& token, const std::string& bytes) {
  write_atomic(staged_path(id, token), bytes);
}

bool BlobStore::has_staged_result(int64_t id, const std::string& token) const {
  return fs::exists(staged_path(id, token));
}

void BlobStore::commit_result(int64_t id, const std::string& token) {
  std::error_code ec;
  fs::rename(staged_path(id, token), result_path(id), ec);
  if (ec) throw StoreError("cannot commit result of job " + std::to_string(id) + ": " + ec.message());
}

std::optional<std::string> BlobStore::read_result(int64_t id) const {
  return read_all(result_path(id));
}

void BlobStore::put_checkpoint(int64_t id, const std::string& bytes) {
  write_atomic(dir_ + "/checkpoints/job-" + std::to_string(id) + ".h5", bytes);
}

std::optional<std::string> BlobStore::read_checkpoint(int64_t id) const {
  return read_all(dir_ + "/checkpoints/job-" + std::to_string(id) + ".h5");
}

bool BlobStore::has_checkpoint(int64_t id) const {
  return fs::exists(dir_ + "/checkpoints/job-" + std::to_string(id) + ".h5");
}

void BlobStore::drop_checkpoint(int64_t id) {
  std::error_code ec;
  fs::remove(dir_ + "/checkpoints/job-" + std::to_string(id) + ".h5", ec);
}

}  // namespace sj::server
