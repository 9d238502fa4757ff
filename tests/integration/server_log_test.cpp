// The server's log against a real vvt-server process: one JSON line per request with its id,
// route pattern, status, size, duration, client and caller; the X-Request-Id taken from the
// request or generated, and echoed in the response and its problem body; failed authentications
// logged; no secret ever written.

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

class ServerLog : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = temp_dir(); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const char* name) const { return (dir_ / name).string(); }

  // Every line of the log, each of which must be a JSON object.
  std::vector<json> lines(const std::string& log) {
    std::vector<json> out;
    std::ifstream in(log);
    std::string line;
    while (std::getline(in, line)) {
      json j = json::parse(line, nullptr, false);
      EXPECT_TRUE(j.is_object()) << "not a JSON object: " << line;
      if (j.is_object()) out.push_back(std::move(j));
    }
    return out;
  }
  static const json* find(const std::vector<json>& all, const std::string& event,
                          const std::string& request_id) {
    for (const auto& j : all) {
      if (j.value("event", "") == event && j.value("request_id", "") == request_id) return &j;
    }
    return nullptr;
  }
  static std::string read_all(const std::string& file) {
    std::ifstream in(file);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

  std::filesystem::path dir_;
};

TEST_F(ServerLog, JsonLinesCarryTheRequestIdRouteStatusAndCallerButNoSecret) {
  const std::string log = path("server.log");
  std::string created_secret;
  {
    ServerProcess server(path("log.db"), {}, {"--log-format", "json"}, log);
    auto admin = server.client();

    // The client's id is kept and echoed.
    auto health =
        admin.request("GET", "/api/v1/health", "", "", {{"X-Request-Id", "bench-7.run:42"}});
    EXPECT_EQ(health.status, 200);
    EXPECT_EQ(health.header("x-request-id"), "bench-7.run:42");

    // An id that is not acceptable (a space, too long) is replaced by a generated one.
    auto odd = admin.request("GET", "/api/v1/health", "", "", {{"X-Request-Id", "has space"}});
    EXPECT_TRUE(std::regex_match(odd.header("x-request-id"), std::regex("[0-9a-f]{16}")))
        << odd.header("x-request-id");
    auto longer =
        admin.request("GET", "/api/v1/health", "", "", {{"X-Request-Id", std::string(129, 'a')}});
    EXPECT_TRUE(std::regex_match(longer.header("x-request-id"), std::regex("[0-9a-f]{16}")));

    // A problem body names the same id as its header; the route is logged as its pattern.
    auto missing = admin.request("GET", "/api/v1/jobs/987654", "", "", {{"X-Request-Id", "q-404"}});
    EXPECT_EQ(missing.status, 404);
    EXPECT_EQ(missing.header("x-request-id"), "q-404");
    EXPECT_EQ(missing.json().value("request_id", ""), "q-404");

    // A token made here, used, and a wrong one: neither secret reaches the log.
    auto token = admin.post_json("/api/v1/tokens", {{"name", "ci-viewer"}, {"role", "viewer"}});
    ASSERT_EQ(token.status, 201) << token.body;
    created_secret = token.json()["token"].get<std::string>();
    auto viewer = server.client(created_secret);
    EXPECT_EQ(viewer.request("GET", "/api/v1/jobs", "", "", {{"X-Request-Id", "as-viewer"}}).status,
              200);
    auto intruder = server.client("wrong-secret-0123456789abcdef");
    EXPECT_EQ(
        intruder.request("GET", "/api/v1/jobs", "", "", {{"X-Request-Id", "intruder"}}).status,
        401);
    EXPECT_EQ(server.terminate(), 0);
  }

  const std::string text = read_all(log);
  EXPECT_EQ(text.find(created_secret), std::string::npos) << "a token secret is in the log";
  EXPECT_EQ(text.find("wrong-secret-0123456789abcdef"), std::string::npos);
  EXPECT_EQ(text.find(kAdminToken), std::string::npos) << "the admin token is in the log";

  const auto all = lines(log);
  const json* h = find(all, "request", "bench-7.run:42");
  ASSERT_NE(h, nullptr) << text;
  EXPECT_EQ((*h)["level"], "info");
  EXPECT_TRUE(std::regex_match((*h)["time"].get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")));
  EXPECT_EQ((*h)["method"], "GET");
  EXPECT_EQ((*h)["route"], "/api/v1/health");
  EXPECT_EQ((*h)["status"], 200);
  EXPECT_EQ((*h)["client"], "127.0.0.1");
  EXPECT_GT((*h)["bytes"].get<int>(), 0);
  EXPECT_GE((*h)["duration_ms"].get<double>(), 0.0);

  const json* nf = find(all, "request", "q-404");
  ASSERT_NE(nf, nullptr);
  EXPECT_EQ((*nf)["route"], "/api/v1/jobs/{id}");  // the pattern, not the path
  EXPECT_EQ((*nf)["status"], 404);
  EXPECT_EQ((*nf)["principal"], "bootstrap-admin");

  const json* v = find(all, "request", "as-viewer");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ((*v)["principal"], "ci-viewer");

  const json* denied = find(all, "auth_failed", "intruder");
  ASSERT_NE(denied, nullptr) << text;
  EXPECT_EQ((*denied)["level"], "warn");
  EXPECT_EQ((*denied)["status"], 401);
  ASSERT_NE(find(all, "request", "intruder"), nullptr);

  bool started = false, stopped = false;
  for (const auto& j : all) {
    started |= j.value("event", "") == "started";
    stopped |= j.value("event", "") == "stopped";
  }
  EXPECT_TRUE(started);
  EXPECT_TRUE(stopped);
}

TEST_F(ServerLog, TextLinesAndTheLevelThreshold) {
  const std::string log = path("text.log");
  {
    ServerProcess server(path("text.db"), {{"VVT_LOG_LEVEL", "warn"}}, {}, log);
    auto admin = server.client();
    EXPECT_EQ(admin.get("/api/v1/health").status, 200);  // info: below the threshold
    auto intruder = server.client("wrong-secret-0123456789abcdef");
    EXPECT_EQ(intruder.request("GET", "/api/v1/jobs", "", "", {{"X-Request-Id", "t-401"}}).status,
              401);
    EXPECT_EQ(server.terminate(), 0);
  }
  const std::string text = read_all(log);
  EXPECT_EQ(text.find(" request "), std::string::npos) << text;  // no info lines
  EXPECT_TRUE(std::regex_search(
      text, std::regex(R"(\d\d:\d\d:\d\d\.\d{3}Z warn auth_failed request_id=t-401 )")))
      << text;
}

TEST_F(ServerLog, AnUnknownLevelOrFormatIsAConfigurationError) {
  for (const auto& args :
       std::vector<std::vector<std::string>>{{"--log-level", "loud"}, {"--log-format", "xml"}}) {
    EXPECT_THROW(ServerProcess(path("bad.db"), {}, args), std::runtime_error) << args[1];
  }
}

}  // namespace
}  // namespace vvt::integration
