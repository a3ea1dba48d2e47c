// Body limits on every route of a real shearjam-server, however the body is framed: a declared
// Content-Length, chunked transfer, no length at all (read to EOF), and a gzip body that inflates
// past the limit all answer 413 naming the limit, and the server keeps serving. Wrong types and
// missing fields answer 400 naming the field on every route that takes a body.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <zlib.h>

#include <csignal>
#include <string>

#include "tests/integration/service_harness.hpp"

namespace sj::test {
namespace {

constexpr size_t kBodyLimit = 4096;
constexpr size_t kUploadLimit = 8192;

std::vector<std::string> limits() {
  return {"--max-body-bytes", std::to_string(kBodyLimit), "--max-upload-bytes",
          std::to_string(kUploadLimit)};
}

// Sends `request` as it is on a fresh connection, closes the sending side and returns the
// status line's code (0: no reply).
int raw_status(int port, const std::string& request) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(uint16_t(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval tv{10, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return 0;
  }
  for (size_t sent = 0; sent < request.size();) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may answer and close before it read everything
    sent += size_t(n);
  }
  ::shutdown(fd, SHUT_WR);
  std::string reply;
  char buf[4096];
  for (ssize_t n; (n = ::recv(fd, buf, sizeof buf, 0)) > 0;) reply.append(buf, size_t(n));
  ::close(fd);
  if (reply.rfind("HTTP/1.1 ", 0) != 0) return 0;
  return std::atoi(reply.c_str() + 9);
}

std::string gzip(const std::string& in) {
  z_stream zs{};
  deflateInit2(&zs, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&zs, uLong(in.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = uInt(in.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = uInt(out.size());
  deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

// A JSON object of about `bytes` bytes: {"pad":"xxxx..."}.
std::string big_json(size_t bytes) { return "{\"pad\":\"" + std::string(bytes, 'x') + "\"}"; }

// The server may answer 413 and close while a client is still sending: that client (this test)
// must not die of SIGPIPE.
struct IgnoreSigpipe : ::testing::Environment {
  void SetUp() override { std::signal(SIGPIPE, SIG_IGN); }
};
const auto* const kIgnoreSigpipe = ::testing::AddGlobalTestEnvironment(new IgnoreSigpipe);

const std::vector<std::string> kJsonRoutes = {
    "/api/jobs", "/api/fits", "/api/worker/claim", "/api/worker/jobs/1/heartbeat",
    "/api/worker/jobs/1/complete", "/api/worker/jobs/1/fail", "/api/jobs/1/cancel"};

TEST(ServiceLimits, DeclaredLengthPastTheLimitIs413OnEveryJsonRoute) {
  TempDir dir("limits-length");
  Server srv(dir.path + "/data", limits());
  httplib::Client cli("127.0.0.1", srv.port());
  for (const auto& route : kJsonRoutes) {
    auto r = cli.Post(route, {{"X-Lease", "x"}}, big_json(kBodyLimit + 10), "application/json");
    ASSERT_TRUE(r) << route;
    EXPECT_EQ(r->status, 413) << route << ": " << r->body;
    EXPECT_NE(r->body.find("--max-body-bytes"), std::string::npos) << route << ": " << r->body;
  }
  // Uploads have their own, larger limit.
  auto put = cli.Put("/api/worker/jobs/1/result", {{"X-Lease", "x"}},
                     std::string(kUploadLimit + 1, 'h'), "application/x-hdf5");
  ASSERT_TRUE(put);
  EXPECT_EQ(put->status, 413) << put->body;
  EXPECT_NE(put->body.find("--max-upload-bytes"), std::string::npos) << put->body;
  EXPECT_EQ(srv.api().get("/api/health").status, 200);
}

TEST(ServiceLimits, ChunkedBodiesAreCountedAsTheyArrive) {
  TempDir dir("limits-chunked");
  Server srv(dir.path + "/data", limits());
  httplib::Client cli("127.0.0.1", srv.port());
  auto chunked = [&](const std::string& route, const std::string& body) {
    return cli.Post(
        route,
        [body](size_t offset, httplib::DataSink& sink) {
          if (offset < body.size()) sink.write(body.data() + offset, std::min<size_t>(512, body.size() - offset));
          if (offset + 512 >= body.size()) sink.done();
          return true;
        },
        "application/json");
  };
  // Over the limit: sent whole on a raw connection (httplib's client gives up on its reply when
  // the server hangs up before the last chunk was written).
  const std::string big = big_json(kBodyLimit * 4);
  for (const auto& route : kJsonRoutes) {
    std::string req = "POST " + route + " HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Lease: x\r\n"
                      "Transfer-Encoding: chunked\r\nContent-Type: application/json\r\n\r\n";
    for (size_t off = 0; off < big.size(); off += 1024) {
      const std::string part = big.substr(off, 1024);
      char size[16];
      std::snprintf(size, sizeof size, "%zx\r\n", part.size());
      req += size + part + "\r\n";
    }
    EXPECT_EQ(raw_status(srv.port(), req + "0\r\n\r\n"), 413) << route;
  }
  // Within the limit a chunked body is read and judged on its content like any other.
  auto ok = chunked("/api/worker/claim", R"({"worker":"chunky"})");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 204) << ok->body;  // empty queue
  auto bad = chunked("/api/worker/claim", R"({"worker":17})");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(json::parse(bad->body)["field"], "worker");
  EXPECT_EQ(srv.api().get("/api/health").status, 200);
}

TEST(ServiceLimits, BodiesWithoutALengthAreNeverBuffered) {
  TempDir dir("limits-nolength");
  Server srv(dir.path + "/data", limits());
  const std::string head =
      "POST /api/worker/claim HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
      "Connection: close\r\n\r\n";
  // Read up to the limit and answered 413, or (cpp-httplib 0.11) the connection is dropped at
  // once; either way nothing past the limit is kept and the server goes on serving.
  for (int i = 0; i < 5; ++i) {
    const int status = raw_status(srv.port(), head + big_json(kBodyLimit * 64));
    EXPECT_TRUE(status == 413 || status == 0) << status;
  }
  EXPECT_EQ(srv.api().get("/api/health").status, 200);
  // A body sent to no route is never buffered, whatever its size.
  const std::string nowhere =
      "POST /api/nowhere HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: chunked\r\n"
      "Connection: close\r\n\r\n";
  std::string chunks;
  for (int i = 0; i < 64; ++i) chunks += "1000\r\n" + std::string(0x1000, 'z') + "\r\n";
  EXPECT_EQ(raw_status(srv.port(), nowhere + chunks + "0\r\n\r\n"), 404);
  EXPECT_EQ(srv.api().get("/api/health").status, 200);
}

TEST(ServiceLimits, CompressedBodiesAreLimitedAfterInflating) {
  TempDir dir("limits-gzip");
  Server srv(dir.path + "/data", limits());
  httplib::Client cli("127.0.0.1", srv.port());
  const std::string bomb = gzip(big_json(1 << 20));  // 1 MiB of JSON in about 1 kB
  ASSERT_LT(bomb.size(), kBodyLimit);
  auto r = cli.Post("/api/worker/claim", {{"Content-Encoding", "gzip"}}, bomb, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 413) << r->body;
  auto ok = cli.Post("/api/worker/claim", {{"Content-Encoding", "gzip"}},
                     gzip(R"({"worker":"zipped"})"), "application/json");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 204) << ok->body;
}

TEST(ServiceLimits, AClientHangingUpMidReplyDoesNotTakeTheServerDown) {
  TempDir dir("limits-hangup");
  Server srv(dir.path + "/data");
  Api api = srv.api();
  std::vector<json> specs;
  for (int k = 0; k < 3000; ++k) specs.push_back(tiny_job(k, "hangup"));
  ASSERT_EQ(api.post("/api/jobs", {{"jobs", specs}}).status, 201);
  for (int round = 0; round < 20; ++round) {
    // Ask for a reply of about a megabyte, then reset the connection before reading it.
    int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(uint16_t(srv.port()));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    const std::string get = "GET /api/jobs?limit=3000 HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    ASSERT_EQ(::send(fd, get.data(), get.size(), MSG_NOSIGNAL), ssize_t(get.size()));
    char first[1];
    ::recv(fd, first, 1, 0);  // the reply has started
    linger hard{1, 0};
    ::setsockopt(fd, SOL_SOCKET, SO_LINGER, &hard, sizeof hard);
    ::close(fd);
  }
  EXPECT_EQ(api.get("/api/health").status, 200);
  EXPECT_TRUE(srv.process().running());
}

// Each body is wrong in one field; the reply must be 400 naming that field.
struct BadBody {
  std::string route, body, field;
};

TEST(ServiceLimits, WrongTypesAndMissingFieldsAre400NamingTheField) {
  TempDir dir("limits-types");
  Server srv(dir.path + "/data", {"--fit-debounce", "3600"});
  Api api = srv.api();
  ASSERT_EQ(api.post("/api/jobs", tiny_job(1, "c")).status, 201);
  Reply claim = api.post("/api/worker/claim", {{"worker", "w"}});
  ASSERT_EQ(claim.status, 200) << claim.body;
  const std::string lease = claim.j["lease"];
  const std::string job = "/api/worker/jobs/" + std::to_string(claim.j["id"].get<int>());
  const std::vector<BadBody> cases = {
      {"/api/jobs", R"({"phi":"dense","gamma_dot":1e-3,"N":16})", "phi"},
      {"/api/jobs", R"({"phi":0.8,"gamma_dot":1e-3,"N":"many"})", "N"},
      {"/api/jobs", R"({"jobs":[{"phi":0.8,"gamma_dot":1e-3,"N":16,"seed":"one"}]})", "jobs[0].seed"},
      {"/api/jobs", R"({"jobs":{"phi":0.8}})", "jobs"},
      {"/api/fits", R"({"model":7})", "model"},
      {"/api/fits", R"({"model":"scaling","campaign":5})", "campaign"},
      {"/api/fits", R"({})", "model"},
      {"/api/worker/claim", R"({"worker":["a"]})", "worker"},
      {"/api/worker/claim", R"({})", "worker"},
      {job + "/heartbeat", R"({"progress":"half"})", "progress"},
      {job + "/heartbeat", R"({"series":{"index":0}})", "series"},
      {job + "/heartbeat", R"({"series":[{"index":-1,"row":{}}]})", "series"},
      {job + "/complete", R"({"summary":3})", "summary"},
      {job + "/complete", R"({})", "summary"},
      {job + "/complete", R"({"summary":{},"series":"rows"})", "series"},
      {job + "/fail", R"({"error":404})", "error"},
      {job + "/fail", R"({"error":"disk","retry":"yes"})", "retry"},
  };
  httplib::Client cli("127.0.0.1", srv.port());
  for (const auto& c : cases) {
    auto r = cli.Post(c.route, {{"X-Lease", lease}}, c.body, "application/json");
    ASSERT_TRUE(r) << c.route;
    EXPECT_EQ(r->status, 400) << c.route << " " << c.body << ": " << r->body;
    json j = json::parse(r->body, nullptr, false);
    EXPECT_EQ(j["field"], c.field) << c.route << " " << c.body << ": " << r->body;
  }
  // A body that is not an object at all names no field but is still the client's fault.
  for (const std::string route : {"/api/jobs", "/api/fits", "/api/worker/claim"}) {
    Reply r = api.post_raw(route, "[1,2,3]");
    EXPECT_EQ(r.status, 400) << route << ": " << r.body;
  }
  // The job survived all of it: its lease still works.
  auto hb = cli.Post(job + "/heartbeat", {{"X-Lease", lease}}, R"({"progress":0.5})", "application/json");
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->status, 200) << hb->body;
}

}  // namespace
}  // namespace sj::test
