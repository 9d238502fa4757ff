#pragma once
// An Application on a temporary database, called without sockets: request in, response out.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "application.hpp"
#include "config.hpp"
#include "synthetic_csv.hpp"

namespace vvt::server::testing {

inline const std::string kAdminToken = "test-admin-token-0123456789";

inline std::filesystem::path make_temp_dir() {
  std::random_device rd;
  auto dir = std::filesystem::temp_directory_path() /
             ("vvt-server-test-" + std::to_string(rd()) + std::to_string(rd()));
  std::filesystem::create_directories(dir);
  return dir;
}

// A closed-loop PRBS experiment on a first-order-plus-lag plant, as CSV text.
inline std::string example_csv(int prbs_order = 9) {
  return vvt::testing::synthetic_experiment_csv(prbs_order);
}

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // The request lines of thousands of in-process requests would bury a failure's output.
    configure_log(LogLevel::warn, LogFormat::text);
    dir_ = make_temp_dir();
    config_.db = (dir_ / "test.db").string();
    config_.web_root = (dir_ / "web").string();
    config_.admin_token = kAdminToken;
    config_.workers = 1;
    std::filesystem::create_directories(dir_ / "web" / "sub");
    write_file(dir_ / "web" / "index.html", "<h1>index</h1>");
    write_file(dir_ / "web" / "sub" / "app.js", "console.log(1);");
    write_file(dir_ / "secret.txt", "top secret");
    app_ = std::make_unique<Application>(config_);
  }
  void TearDown() override {
    app_.reset();
    std::filesystem::remove_all(dir_);
  }

  static void write_file(const std::filesystem::path& p, const std::string& text) {
    std::ofstream(p) << text;
  }

  Response call(const std::string& method, const std::string& target, const std::string& body = "",
                const std::string& content_type = "", const std::string& token = kAdminToken) {
    std::map<std::string, std::string> headers;
    if (!content_type.empty()) headers["Content-Type"] = content_type;
    if (!token.empty()) headers["Authorization"] = "Bearer " + token;
    return app_->handle(make_request(method, target, body, headers));
  }
  Response post_json(const std::string& target, const nlohmann::json& body,
                     const std::string& token = kAdminToken) {
    return call("POST", target, body.dump(), "application/json", token);
  }
  static nlohmann::json body(const Response& r) { return nlohmann::json::parse(r.body); }

  // Creates a token of the role and returns its secret.
  std::string token_for(const std::string& role) {
    auto r = post_json("/api/v1/tokens", {{"name", role + "-token"}, {"role", role}});
    EXPECT_EQ(r.status, 201) << r.body;
    return body(r)["token"];
  }

  std::filesystem::path dir_;
  ServerConfig config_;
  std::unique_ptr<Application> app_;
};

}  // namespace vvt::server::testing
