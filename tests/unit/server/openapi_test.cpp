// api/openapi.yaml and the router agree: every documented (method, path) is a route and every
// route is documented. (The integration test also calls each path on a real server.)

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "embedded_resources.hpp"
#include "server_test_support.hpp"

namespace vvt::server::testing {
namespace {

std::set<std::pair<std::string, std::string>> documented_operations(const std::string& yaml) {
  std::set<std::pair<std::string, std::string>> out;
  std::istringstream in(yaml);
  std::string line, current;
  bool in_paths = false;
  const std::regex path_line(R"(^  (/[^:\s]*):\s*$)");
  const std::regex method_line(R"(^    (get|put|post|delete|patch|head|options):)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (line == "paths:") {
      in_paths = true;
      continue;
    }
    if (!in_paths) continue;
    if (!line.empty() && line[0] != ' ' && line[0] != '#') break;  // next top-level key
    if (std::regex_search(line, m, path_line)) {
      current = m[1];
    } else if (!current.empty() && std::regex_search(line, m, method_line)) {
      std::string method = m[1];
      for (auto& c : method) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      out.emplace(method, current);
    }
  }
  return out;
}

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
