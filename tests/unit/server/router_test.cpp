#include <gtest/gtest.h>

#include "router.hpp"

namespace vvt::server {
namespace {

Response text(const std::string& s) {
  Response r;
  r.body = s;
  return r;
}

TEST(Router, MatchesLiteralAndCapturedSegments) {
  Router router;
  router.add("GET", "/api/v1/models", Role::viewer, [](RouteContext&) { return text("list"); });
  router.add("GET", "/api/v1/models/{id}", Role::viewer,
             [](RouteContext& c) { return text("get " + c.params.at("id")); });
  router.add("DELETE", "/api/v1/models/{id}", Role::operator_,
             [](RouteContext&) { return text("del"); });
  router.add(
      "DELETE", "/api/v1/families/{id}/models/{model_id}", Role::operator_,
      [](RouteContext& c) { return text(c.params.at("id") + "/" + c.params.at("model_id")); });

  auto m = router.match("GET", "/api/v1/models/42");
  ASSERT_NE(m.route, nullptr);
  EXPECT_EQ(m.route->pattern, "/api/v1/models/{id}");
  EXPECT_EQ(m.params.at("id"), "42");

  m = router.match("DELETE", "/api/v1/families/3/models/9");
  ASSERT_NE(m.route, nullptr);
  EXPECT_EQ(m.params.at("id"), "3");
  EXPECT_EQ(m.params.at("model_id"), "9");

  EXPECT_NE(router.match("GET", "/api/v1/models").route, nullptr);
}

TEST(Router, DistinguishesNoRouteFromWrongMethod) {
  Router router;
  router.add("GET", "/api/v1/models/{id}", Role::viewer, [](RouteContext&) { return text(""); });
  router.add("DELETE", "/api/v1/models/{id}", Role::viewer, [](RouteContext&) { return text(""); });

  auto wrong_method = router.match("PUT", "/api/v1/models/1");
  EXPECT_EQ(wrong_method.route, nullptr);
  EXPECT_TRUE(wrong_method.path_matched);
  EXPECT_EQ(wrong_method.allowed, "GET, DELETE");

  for (const char* path : {"/api/v1/models/", "/api/v1/models/1/", "/api/v1/models/1/x",
                           "/api/v1/model/1", "/api/v1/models//", "", "api/v1/models/1"}) {
    auto none = router.match("GET", path);
    EXPECT_EQ(none.route, nullptr) << path;
    EXPECT_FALSE(none.path_matched) << path;
  }
}

TEST(Router, HeadIsServedByGet) {
  Router router;
  router.add("GET", "/x", Role::none, [](RouteContext&) { return text("x"); });
  EXPECT_NE(router.match("HEAD", "/x").route, nullptr);
}

TEST(Roles, OrderAndNames) {
  EXPECT_EQ(role_from_name("viewer"), Role::viewer);
  EXPECT_EQ(role_from_name("operator"), Role::operator_);
  EXPECT_EQ(role_from_name("admin"), Role::admin);
  EXPECT_EQ(role_from_name("root"), Role::none);
  EXPECT_EQ(role_name(Role::operator_), "operator");
  EXPECT_LT(static_cast<int>(Role::viewer), static_cast<int>(Role::operator_));
  EXPECT_LT(static_cast<int>(Role::operator_), static_cast<int>(Role::admin));
}

}  // namespace
}  // namespace vvt::server
