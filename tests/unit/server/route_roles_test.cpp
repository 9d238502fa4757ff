// Every route needs a role, except an explicit allow-list of public ones; the WebSocket endpoints
// authenticate their peers themselves (agents by their bench token, the stream by a ticket that a
// viewer fetched).

#include <gtest/gtest.h>

#include <set>

#include "server_test_support.hpp"

namespace vvt::server::testing {
namespace {

TEST_F(ServerTest, EveryRouteNeedsARoleExceptTheAllowList) {
  const std::set<std::string> public_routes = {"/api/v1/health", "/api/v1/openapi.yaml",
                                               "/metrics"};
  const std::set<std::string> self_authenticating = {"/api/v1/agents/connect", "/api/v1/stream"};
  std::size_t checked = 0;
  for (const auto& route : app_->router().routes()) {
    ++checked;
    if (public_routes.count(route.pattern)) {
      EXPECT_EQ(route.required_role, Role::none) << route.pattern;
      continue;
    }
    if (self_authenticating.count(route.pattern)) {
      EXPECT_EQ(route.required_role, Role::none) << route.pattern;
      EXPECT_FALSE(route.websocket.empty()) << route.pattern << " must be a WebSocket endpoint";
      continue;
    }
    EXPECT_NE(route.required_role, Role::none) << route.method << " " << route.pattern;
    EXPECT_TRUE(route.websocket.empty()) << route.pattern;
    // A stream ticket is a way to read, so a viewer may fetch one; a dry-run validation writes
    // nothing.
    if (route.method != "GET" && route.pattern != "/api/v1/stream/tickets" &&
        route.pattern != "/api/v1/controllers/{id}/validate") {
      EXPECT_GE(route.required_role, Role::operator_) << route.method << " " << route.pattern;
    }
  }
  EXPECT_GT(checked, 40u);
}

TEST_F(ServerTest, WhoamiNamesTheCallersRole) {
  const std::string viewer = token_for("viewer");
  const auto r = call("GET", "/api/v1/whoami", "", "", viewer);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(body(r)["role"], "viewer");
  EXPECT_EQ(body(r)["name"], "viewer-token");
  EXPECT_EQ(body(call("GET", "/api/v1/whoami"))["role"], "admin");
  EXPECT_EQ(call("GET", "/api/v1/whoami", "", "", "").status, 401);
}

}  // namespace
}  // namespace vvt::server::testing
