// api/openapi.yaml and the router agree: every documented (method, path) is a route and every
// route is documented. (The integration test also calls each path on a real server.)

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "embedded_resources.hpp"
#include "openapi_operations.hpp"
#include "server_test_support.hpp"
#include "test_paths.hpp"

namespace vvt::server::testing {
namespace {

using vvt::testing::documented_operations;

TEST(OpenApi, EmbeddedCopyIsTheSourceFile) {
  std::ifstream in(std::string(VVT_SOURCE_DIR) + "/api/openapi.yaml");
  std::stringstream file;
  file << in.rdbuf();
  EXPECT_EQ(file.str(), std::string(embedded_openapi_yaml()));
}

TEST_F(ServerTest, EveryDocumentedOperationIsARouteAndEveryRouteIsDocumented) {
  const auto documented = documented_operations(std::string(embedded_openapi_yaml()));
  ASSERT_GT(documented.size(), 20u);
  std::set<std::pair<std::string, std::string>> served;
  for (const auto& route : app_->router().routes()) served.emplace(route.method, route.pattern);
  for (const auto& op : documented) {
    EXPECT_TRUE(served.count(op)) << op.first << " " << op.second
                                  << " is documented but not served";
  }
  for (const auto& op : served) {
    EXPECT_TRUE(documented.count(op))
        << op.first << " " << op.second << " is served but not documented";
  }
}

TEST_F(ServerTest, OpenApiIsServed) {
  auto r = call("GET", "/api/v1/openapi.yaml", "", "", "");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "application/yaml");
  EXPECT_EQ(r.body, std::string(embedded_openapi_yaml()));
}

}  // namespace
}  // namespace vvt::server::testing
