// Every (method, path) of api/openapi.yaml is answered by a real server (not "no such path", not
// 405), and a few undocumented ones are not.

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "openapi_operations.hpp"
#include "server_process.hpp"
#include "test_paths.hpp"

namespace vvt::integration {
namespace {

std::set<std::pair<std::string, std::string>> documented_operations() {
  std::ifstream in(std::string(VVT_SOURCE_DIR) + "/api/openapi.yaml");
  std::stringstream text;
  text << in.rdbuf();
  return vvt::testing::documented_operations(text.str());
}

TEST(OpenApiServed, EveryDocumentedOperationIsAnswered) {
  const auto dir = temp_dir();
  ServerProcess server((dir / "openapi.db").string());
  auto c = server.client();
  const auto operations = documented_operations();
  ASSERT_GT(operations.size(), 20u);
  for (const auto& [method, path] : operations) {
    const std::string target = std::regex_replace(
        std::regex_replace(path, std::regex(R"(\{model_id\})"), "1"), std::regex(R"(\{id\})"), "1");
    const bool csv = path == "/api/v1/experiments" && method == "POST";
    const auto r = c.request(
        method, target, method == "GET" || method == "DELETE" ? "" : "{}",
        method == "GET" || method == "DELETE" ? "" : (csv ? "text/csv" : "application/json"));
    EXPECT_NE(r.status, 405) << method << " " << path;
    EXPECT_EQ(r.body.find("problems/no-route"), std::string::npos)
        << method << " " << path << ": " << r.body;
  }
  // And the converse on the wire: paths that are not documented are not served.
  for (const char* path :
       {"/api/v1/agents", "/api/v1/model", "/api/v2/models", "/api/v1/jobs/1/start"}) {
    const auto r = c.get(path);
    EXPECT_EQ(r.status, 404) << path;
    EXPECT_NE(r.body.find("problems/no-route"), std::string::npos) << path;
  }
  server.terminate();
  std::filesystem::remove_all(dir);
}

TEST(OpenApiServed, ServesTheDocumentTheHealthAndTheDashboard) {
  const auto dir = temp_dir();
  ServerProcess server((dir / "openapi.db").string());
  client::HttpClient anonymous(server.url());
  std::ifstream in(std::string(VVT_SOURCE_DIR) + "/api/openapi.yaml");
  std::stringstream file;
  file << in.rdbuf();
  auto doc = anonymous.get("/api/v1/openapi.yaml");
  EXPECT_EQ(doc.status, 200);
  EXPECT_EQ(doc.body, file.str());
  auto health = anonymous.get("/api/v1/health");
  ASSERT_EQ(health.status, 200);
  EXPECT_EQ(health.json()["database"], "ok");
  auto index = anonymous.get("/");
  EXPECT_EQ(index.status, 200);
  EXPECT_NE(index.header("content-type").find("text/html"), std::string::npos);
  auto metrics = anonymous.get("/metrics");
  EXPECT_EQ(metrics.status, 200);
  EXPECT_NE(
      metrics.body.find(
          "vvt_http_requests_total{route=\"/api/v1/health\",method=\"GET\",status=\"200\"} 1"),
      std::string::npos);
  EXPECT_EQ(server.terminate(), 0);  // graceful SIGTERM exits 0
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vvt::integration
