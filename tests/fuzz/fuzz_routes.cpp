// Every route of shearjam-server, in process: the real App (pre-routing token check, error and
// exception handlers, body limit, the registered routes) over a real SQLite store and blob
// directory in a fresh temporary directory per input. The input is a sequence of raw HTTP/1.1
// requests separated by lines "===" (seeds are readable files); "$ID" and "$LEASE" in a request
// stand for the id and lease token of the last successful claim, so the fuzzer can reach the
// lease-holding worker calls. Requests without Content-Length are read to their end, as httplib
// reads a length-less body.
//
// SJ_FUZZ_VERBOSE=1 prints each request line with its reply (for writing seeds).
//
// Findings: a crash or sanitizer report, and any 5xx reply other than 503 (fits disabled) and
// 507 (disk full): bad input must get 4xx naming the field, never an internal error.
#include <httplib.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "server/app.hpp"
#include "server/fit_service.hpp"
#include "server/store/sqlite_job_store.hpp"
#include "tests/fuzz/fuzz_check.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// One request in, the reply out (kept apart, unlike httplib's BufferStream).
class RequestStream final : public httplib::Stream {
 public:
  explicit RequestStream(std::string in) : in_(std::move(in)) {}
  bool is_readable() const override { return true; }
  bool is_writable() const override { return true; }
  ssize_t read(char* ptr, size_t size) override {
    const size_t n = in_.copy(ptr, size, pos_);
    pos_ += n;
    return ssize_t(n);
  }
  ssize_t write(const char* ptr, size_t size) override {
    out_.append(ptr, size);
    return ssize_t(size);
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 40000;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = "127.0.0.1";
    port = 8080;
  }
  socket_t socket() const override { return INVALID_SOCKET; }
  const std::string& reply() const { return out_; }

 private:
  std::string in_, out_;
  size_t pos_ = 0;
};

// httplib keeps process_request protected; a pointer to it, formed in a subclass, calls it on
// the App's server (the route table and handlers stay exactly those of shearjam-server).
struct ServerAccess : httplib::Server {
  static auto process() { return &ServerAccess::process_request; }
};

struct Reply {
  int status = 0;
  std::string body;
};

Reply parse_reply(const std::string& raw) {
  Reply r;
  if (raw.rfind("HTTP/1.1 ", 0) == 0 && raw.size() >= 12) r.status = std::atoi(raw.c_str() + 9);
  const size_t head_end = raw.find("\r\n\r\n");
  if (head_end != std::string::npos) r.body = raw.substr(head_end + 4);
  return r;
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
    s.replace(p, from.size(), to);
}

std::vector<std::string> split_requests(const std::string& input) {
  std::vector<std::string> out;
  const std::string sep = "\n===\n";
  size_t start = 0;
  while (out.size() < 16) {  // bounded work per input
    const size_t p = input.find(sep, start);
    out.push_back(input.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos) break;
    start = p + sep.size();
  }
  return out;
}

const fs::path& scratch_root() {
  static const fs::path root = [] {
    const char* dir = std::getenv("TMPDIR");
    fs::path p = fs::path(dir && *dir ? dir : "/tmp") /
                 ("sj_fuzz_routes_" + std::to_string(::getpid()));
    fs::remove_all(p);
    return p;
  }();
  return root;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sj::server;
  const fs::path dir = scratch_root();
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    SqliteStoreOptions so;
    so.path = (dir / "shearjam.sqlite").string();
    so.lease_seconds = 60;
    so.engine_version = "fuzz";
    so.readers = 1;
    SqliteJobStore store(so);
    BlobStore blobs(dir.string());
    FitService fits(store, FitServiceOptions{});  // not started: fits run on the request thread
    ServiceLimits limits;
    limits.max_body_bytes = 1 << 16;  // small limits, so the fuzzer can reach them
    limits.max_upload_bytes = 1 << 16;
    limits.max_batch = 8;
    ServiceContext ctx{store, blobs, limits, 60, &fits};
    App app(ctx, AppOptions{});
    auto process = ServerAccess::process();

    std::string last_id = "0", last_lease = "none";
    for (std::string req : split_requests(std::string(reinterpret_cast<const char*>(data), size))) {
      replace_all(req, "$ID", last_id);
      replace_all(req, "$LEASE", last_lease);
      RequestStream strm(req);
      bool closed = false;
      (app.server().*process)(strm, /*close_connection=*/true, closed, [](httplib::Request&) {});
      const Reply r = parse_reply(strm.reply());
      static const bool verbose = std::getenv("SJ_FUZZ_VERBOSE") != nullptr;
      if (verbose)
        std::fprintf(stderr, "%s -> %d %s\n", req.substr(0, req.find('\r')).c_str(), r.status,
                     r.body.substr(0, 200).c_str());
      if (r.status >= 500 && r.status != 503 && r.status != 507)
        sj::fuzz::broken("reply " + std::to_string(r.status) + " " + r.body + " to\n" + req);
      if (r.status == 200 && req.find("/api/worker/claim") != std::string::npos) {
        const json j = json::parse(r.body, nullptr, false);
        if (j.is_object() && j.contains("id") && j.contains("lease")) {
          last_id = j["id"].dump();
          last_lease = j["lease"].is_string() ? j["lease"].get<std::string>() : "none";
        }
      }
    }
  }
  fs::remove_all(dir);
  return 0;
}
