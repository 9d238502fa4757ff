#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "config.hpp"
#include "http_message.hpp"

namespace vvt::server {
namespace {

std::map<std::string, std::string> g_env;
const char* fake_getenv(const char* name) {
  auto it = g_env.find(name);
  return it == g_env.end() ? nullptr : it->second.c_str();
}

TEST(Config, FlagsOverrideEnvironmentOverrideDefaults) {
  g_env = {{"VVT_PORT", "9000"}, {"VVT_DB", "/tmp/env.db"}, {"VVT_WORKERS", "3"}};
  auto c = parse_config({"--port", "9100", "--max-body-mb=2", "--admin-token", "0123456789abcdef"},
                        fake_getenv);
  EXPECT_EQ(c.port, 9100);
  EXPECT_EQ(c.db, "/tmp/env.db");
  EXPECT_EQ(c.workers, 3);
  EXPECT_EQ(c.max_body_bytes, 2LL << 20);
  EXPECT_EQ(c.admin_token, "0123456789abcdef");
  EXPECT_EQ(c.bind, "127.0.0.1");
}

TEST(Config, APostgresqlUrlSelectsThatBackendAndAPathSqlite) {
  g_env.clear();
  for (const char* url : {"postgresql://vvt:secret@db:5432/vvt", "postgres://vvt@db/vvt"}) {
    const auto c = parse_config({"--db", url}, fake_getenv);
    EXPECT_EQ(c.db, url);
    EXPECT_TRUE(is_postgresql_url(c.db)) << url;
  }
  g_env = {{"VVT_DB", "postgresql://vvt@db/vvt"}};
  EXPECT_TRUE(is_postgresql_url(parse_config({}, fake_getenv).db));
  g_env.clear();
  const auto file = parse_config({"--db", "var/postgresql.db"}, fake_getenv);
  EXPECT_EQ(file.db, "var/postgresql.db");
  EXPECT_FALSE(is_postgresql_url(file.db));
  EXPECT_FALSE(is_postgresql_url("postgresql.db"));
}

TEST(Config, AdminTokenFromAFileKeepsItOffTheCommandLine) {
  g_env.clear();
  const auto path =
      std::filesystem::temp_directory_path() / ("vvt-token-" + std::to_string(::getpid()) + ".txt");
  std::ofstream(path) << "fedcba9876543210fedcba\n";  // a trailing newline, as `echo` writes
  EXPECT_EQ(parse_config({"--admin-token-file", path.string()}, fake_getenv).admin_token,
            "fedcba9876543210fedcba");
  g_env = {{"VVT_ADMIN_TOKEN_FILE", path.string()}};
  EXPECT_EQ(parse_config({}, fake_getenv).admin_token, "fedcba9876543210fedcba");
  std::ofstream(path) << "short\n";
  EXPECT_THROW(parse_config({}, fake_getenv), ConfigError);  // the length rule still holds
  std::filesystem::remove(path);
  try {
    parse_config({}, fake_getenv);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos) << e.what();
  }
  g_env.clear();
}

TEST(Config, RejectsBadValuesNamingThem) {
  g_env.clear();
  EXPECT_THROW(parse_config({"--port", "70000"}, fake_getenv), ConfigError);
  EXPECT_THROW(parse_config({"--workers", "0"}, fake_getenv), ConfigError);
  EXPECT_THROW(parse_config({"--admin-token", "short"}, fake_getenv), ConfigError);
  EXPECT_THROW(parse_config({"--nope", "1"}, fake_getenv), ConfigError);
  EXPECT_THROW(parse_config({"--port"}, fake_getenv), ConfigError);
  g_env = {{"VVT_PORT", "eighty"}};
  try {
    parse_config({}, fake_getenv);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("VVT_PORT"), std::string::npos);
  }
}

TEST(Config, LogAndReplicaOptions) {
  g_env = {{"VVT_LOG_FORMAT", "json"}, {"VVT_REPLICA_ID", "server-2"}};
  auto c = parse_config({"--log-level", "warn", "--job-lease-s", "5"}, fake_getenv);
  EXPECT_EQ(c.log_level, LogLevel::warn);
  EXPECT_EQ(c.log_format, LogFormat::json_lines);
  EXPECT_EQ(c.replica_id, "server-2");
  EXPECT_EQ(c.job_lease_s, 5);
  g_env.clear();
  EXPECT_EQ(parse_config({}, fake_getenv).replica_id, "default");
  EXPECT_THROW(parse_config({"--log-level", "loud"}, fake_getenv), ConfigError);
  EXPECT_THROW(parse_config({"--log-format", "xml"}, fake_getenv), ConfigError);
  EXPECT_THROW(parse_config({"--replica-id", "has space"}, fake_getenv), ConfigError);
  EXPECT_THROW(parse_config({"--replica-id", ""}, fake_getenv), ConfigError);
  EXPECT_THROW(parse_config({"--job-lease-s", "1"}, fake_getenv), ConfigError);
}

TEST(HttpMessage, RequestIdIsTakenWhenAcceptableElseGenerated) {
  EXPECT_EQ(make_request("GET", "/", "", {{"X-Request-Id", "abc-1.2:3_4"}}).id, "abc-1.2:3_4");
  const auto a = make_request("GET", "/", "", {{"X-Request-Id", "no spaces"}}).id;
  const auto b = make_request("GET", "/").id;
  EXPECT_EQ(a.size(), 16u);
  EXPECT_NE(a, b);
  EXPECT_TRUE(acceptable_request_id(std::string(128, 'x')));
  EXPECT_FALSE(acceptable_request_id(std::string(129, 'x')));
  EXPECT_FALSE(acceptable_request_id(""));
  EXPECT_FALSE(acceptable_request_id("a\nb"));
}

TEST(HttpMessage, SplitsAndDecodesTheTarget) {
  auto r = make_request("GET", "/api/v1/x%20y?limit=5&name=a+b%26c&flag", "",
                        {{"Content-Type", "Text/CSV; charset=utf-8"}});
  EXPECT_TRUE(r.target_valid);
  EXPECT_EQ(r.path, "/api/v1/x y");
  EXPECT_EQ(r.query.at("limit"), "5");
  EXPECT_EQ(r.query.at("name"), "a b&c");
  EXPECT_EQ(r.query.at("flag"), "");
  EXPECT_EQ(r.media_type(), "text/csv");
}

TEST(HttpMessage, RejectsBadEscapesAndEncodedNul) {
  EXPECT_FALSE(make_request("GET", "/a%2").target_valid);
  EXPECT_FALSE(make_request("GET", "/a%zz").target_valid);
  EXPECT_FALSE(make_request("GET", "/a%00b").target_valid);
  EXPECT_FALSE(make_request("GET", "/a?x=%0").target_valid);
}

}  // namespace
}  // namespace vvt::server
