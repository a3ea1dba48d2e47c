// The access rules of server/access.hpp as pure functions: which token opens which routes, which
// Host names count as this server, and which Origins are the same site.
#include "server/access.hpp"

#include <gtest/gtest.h>

namespace sj::server {
namespace {

TEST(Access, TokensPerRouteClass) {
  AccessTokens none;
  EXPECT_FALSE(check_token(none, RouteClass::kWorker, ""));
  EXPECT_FALSE(check_token(none, RouteClass::kSubmit, "Bearer anything"));

  AccessTokens split{"", "w", "s"};
  EXPECT_FALSE(check_token(split, RouteClass::kWorker, "Bearer w"));
  EXPECT_TRUE(check_token(split, RouteClass::kWorker, "Bearer s"));
  EXPECT_FALSE(check_token(split, RouteClass::kSubmit, "Bearer s"));
  EXPECT_TRUE(check_token(split, RouteClass::kSubmit, "Bearer w"));
  EXPECT_EQ(check_token(split, RouteClass::kSubmit, "")->field, "Authorization");

  // Only a worker token: worker routes need it, the others stay open.
  AccessTokens worker_only{"", "w", ""};
  EXPECT_TRUE(is_protected(worker_only, RouteClass::kWorker));
  EXPECT_FALSE(is_protected(worker_only, RouteClass::kSubmit));
  EXPECT_FALSE(check_token(worker_only, RouteClass::kSubmit, ""));

  AccessTokens admin{"a", "", ""};
  EXPECT_FALSE(check_token(admin, RouteClass::kWorker, "Bearer a"));
  EXPECT_FALSE(check_token(admin, RouteClass::kSubmit, "Bearer a"));
  EXPECT_TRUE(check_token(admin, RouteClass::kSubmit, "Bearer a "));
  EXPECT_TRUE(check_token(admin, RouteClass::kSubmit, "bearer a"));
  EXPECT_TRUE(check_token(admin, RouteClass::kSubmit, "Bearer "));

  EXPECT_EQ(route_class("/api/worker/claim"), RouteClass::kWorker);
  EXPECT_EQ(route_class("/api/jobs/3/cancel"), RouteClass::kSubmit);
  EXPECT_EQ(route_class("/api/workers"), RouteClass::kSubmit);
}

TEST(Access, LoopbackAddresses) {
  for (const char* h : {"127.0.0.1", "127.3.2.1", "localhost", "::1", "[::1]", "LOCALHOST"})
    EXPECT_TRUE(is_loopback_address(h)) << h;
  for (const char* h : {"0.0.0.0", "::", "10.0.0.1", "128.0.0.1", "example.org", ""})
    EXPECT_FALSE(is_loopback_address(h)) << h;
}

TEST(Access, HostNamesOfThisServer) {
  HostPolicy p{"0.0.0.0", {"shearjam.lab"}, "node07"};
  for (const char* h : {"127.0.0.1:8080", "localhost", "LocalHost:1", "app.localhost:3",
                        "192.168.1.9:8080", "[::1]:8080", "[fe80::1]", "node07:8080",
                        "shearjam.lab", "shearjam.lab.:80", ""})
    EXPECT_FALSE(check_host(p, h)) << h;
  for (const char* h : {"evil.example", "localhost.evil.example:8080", "node07.evil.example",
                        "127.0.0.1.nip.io", "shearjam.lab.evil"}) {
    auto e = check_host(p, h);
    ASSERT_TRUE(e) << h;
    EXPECT_EQ(e->field, "Host");
  }
  HostPolicy bound{"my-server.internal", {}, ""};
  EXPECT_FALSE(check_host(bound, "my-server.internal:8080"));
  HostPolicy any{"127.0.0.1", {"*"}, ""};
  EXPECT_FALSE(check_host(any, "whatever.example"));
}

TEST(Access, OriginMustBeTheHostItself) {
  HostPolicy p{"127.0.0.1", {}, ""};
  EXPECT_FALSE(check_origin(p, "127.0.0.1:8080", ""));
  EXPECT_FALSE(check_origin(p, "127.0.0.1:8080", "http://127.0.0.1:8080"));
  EXPECT_FALSE(check_origin(p, "localhost:8080", "http://LOCALHOST:8080"));
  // Behind a TLS proxy that rewrites Host: the proxy's public name is listed.
  HostPolicy proxied{"127.0.0.1", {"jam.example.org"}, ""};
  EXPECT_FALSE(check_origin(proxied, "127.0.0.1:8080", "https://jam.example.org"));
  EXPECT_TRUE(check_origin(proxied, "127.0.0.1:8080", "https://evil.example.org"));
  for (const char* o : {"http://127.0.0.1:9090", "http://evil.example", "null", "file://",
                        "http://localhost:8080"}) {
    auto e = check_origin(p, "127.0.0.1:8080", o);
    ASSERT_TRUE(e) << o;
    EXPECT_EQ(e->field, "Origin");
  }
}

}  // namespace
}  // namespace sj::server
