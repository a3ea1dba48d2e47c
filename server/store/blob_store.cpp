// Files under <data>/results and <data>/checkpoints. A write is: temporary file, write, fsync,
// rename over the final name, fsync of the directory (the rename is only durable then).
#include "server/store/blob_store.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "server/store/store_error.hpp"

namespace sj::server {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void fail_errno(const std::string& what, int err) {
  throw StoreError(what + ": " + std::strerror(err));
}

// Closes on scope exit; close errors are checked explicitly where they matter.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

void fsync_dir(const std::string& dir) {
  Fd d{::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)};
  if (d.fd < 0) fail_errno("cannot open directory " + dir, errno);
  if (::fsync(d.fd) != 0) fail_errno("cannot fsync directory " + dir, errno);
}

void write_durable(const std::string& path, const std::string& bytes) {
  Fd f{::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)};
  if (f.fd < 0) fail_errno("cannot create " + path, errno);
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(f.fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail_errno("cannot write " + path, errno);  // ENOSPC, EROFS, EFBIG, EDQUOT
    done += size_t(n);
  }
  if (::fsync(f.fd) != 0) fail_errno("cannot fsync " + path, errno);
  const int fd = f.fd;
  f.fd = -1;
  if (::close(fd) != 0) fail_errno("cannot close " + path, errno);
}

// On any failure the temporary goes and the old file (if any) stays.
void write_atomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  try {
    write_durable(tmp, bytes);
    if (::rename(tmp.c_str(), path.c_str()) != 0) fail_errno("cannot rename " + tmp, errno);
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  fsync_dir(fs::path(path).parent_path().string());
}

std::optional<std::string> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

int remove_temporaries(const std::string& dir) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_regular_file(ec) && ends_with(e.path().filename().string(), ".tmp")) {
      if (fs::remove(e.path(), ec)) ++n;
    }
  }
  return n;
}

}  // namespace

BlobStore::BlobStore(std::string dir) : dir_(std::move(dir)) {
  fs::create_directories(dir_ + "/results");
  fs::create_directories(dir_ + "/checkpoints");
  removed_at_start_ = remove_temporaries(dir_ + "/results") + remove_temporaries(dir_ + "/checkpoints");
  // Fail at start, naming the directory, rather than at the first upload (a read-only mount).
  const std::string probe = dir_ + "/results/.write-probe.tmp";
  try {
    write_durable(probe, "");
  } catch (const StoreError& e) {
    throw StoreError("data directory " + dir_ + " is not writable (" + e.what() + ")");
  }
  ::unlink(probe.c_str());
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
  if (::rename(staged_path(id, token).c_str(), result_path(id).c_str()) != 0)
    fail_errno("cannot commit result of job " + std::to_string(id), errno);
  fsync_dir(dir_ + "/results");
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

int BlobStore::remove_staged_unless(const std::function<bool(int64_t, const std::string&)>& live) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_ + "/results", ec)) {
    // job-ID.TOKEN.part
    const std::string name = e.path().filename().string();
    if (name.rfind("job-", 0) != 0 || !ends_with(name, ".part")) continue;
    const std::string mid = name.substr(4, name.size() - 4 - 5);
    const size_t dot = mid.find('.');
    if (dot == std::string::npos) continue;
    int64_t id = 0;
    try {
      id = std::stoll(mid.substr(0, dot));
    } catch (const std::exception&) {
      continue;
    }
    if (!live(id, mid.substr(dot + 1)) && fs::remove(e.path(), ec)) ++n;
  }
  return n;
}

}  // namespace sj::server
