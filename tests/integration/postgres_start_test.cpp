// vvt-server on a postgresql:// URL: it migrates a fresh database at start, answers, keeps the
// password out of what it prints, stores what it is given in PostgreSQL (a second server on the
// same database sees it), and refuses a database whose schema is newer than it knows.

#include <gtest/gtest.h>

#include <string>

#include "postgres_server.hpp"
#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

TEST(PostgresStart, MigratesAFreshDatabaseAndKeepsThePasswordOutOfTheStartLine) {
  VVT_REQUIRE_POSTGRES(pg);
  const std::string url = pg->create_database();
  // Trust authentication ignores the password; the server must not print it all the same.
  std::string with_password = url;
  with_password.replace(with_password.find("vvt@"), 4, "vvt:s3cret-pw@");
  std::int64_t bench_id = 0;
  {
    ServerProcess server(with_password);
    EXPECT_EQ(server.start_line().find("s3cret-pw"), std::string::npos) << server.start_line();
    EXPECT_NE(server.start_line().find("postgresql://"), std::string::npos) << server.start_line();
    auto c = server.client();
    const auto health = c.get("/api/v1/health");
    ASSERT_EQ(health.status, 200) << health.body;
    EXPECT_EQ(health.json()["database"], "ok");
    EXPECT_GT(health.json()["schema_version"].get<int>(), 0);
    const auto metrics = c.get("/metrics");
    EXPECT_NE(metrics.body.find("vvt_database_size_bytes "), std::string::npos);
    EXPECT_EQ(metrics.body.find("vvt_database_size_bytes 0\n"), std::string::npos)
        << "pg_database_size not reported";
    const auto created = c.post_json("/api/v1/benches", {{"name", "cell-pg"}, {"driver", "sim"}});
    ASSERT_EQ(created.status, 201) << created.body;
    bench_id = created.json()["id"];
    // A second bench of the same name: the repository's outcome, answered 409.
    EXPECT_EQ(c.post_json("/api/v1/benches", {{"name", "cell-pg"}, {"driver", "sim"}}).status, 409);
    EXPECT_EQ(server.terminate(), 0);
  }
  // Another server process on the same database (no file in between) finds the bench.
  ServerProcess again(url);
  auto c = again.client();
  const auto got = c.get("/api/v1/benches/" + std::to_string(bench_id));
  ASSERT_EQ(got.status, 200) << got.body;
  EXPECT_EQ(got.json()["name"], "cell-pg");
  EXPECT_EQ(again.terminate(), 0);
}

TEST(PostgresStart, RefusesToStartOnANewerSchema) {
  VVT_REQUIRE_POSTGRES(pg);
  const std::string url = pg->create_database();
  {
    ServerProcess server(url);
    // Answered: the listener runs, with its SIGTERM handler (the start line comes just before).
    EXPECT_EQ(server.client().get("/api/v1/health").status, 200);
    EXPECT_EQ(server.terminate(), 0);
  }
  pg->exec(url, "INSERT INTO schema_migrations VALUES (9999, '9999_future', 'x')");
  EXPECT_THROW(ServerProcess{url}, std::runtime_error);
}

TEST(PostgresStart, AnUnreachableServerIsAnErrorNamingItWithoutThePassword) {
  const auto [code, out] = run_command(std::string(VVT_SERVER_PATH) +
                                       " --port 0 --db postgresql://vvt:hunter2@127.0.0.1:1/none"
                                       " 2>&1");
  EXPECT_EQ(code, 1) << out;
  EXPECT_NE(out.find("127.0.0.1:1/none"), std::string::npos) << out;
  EXPECT_EQ(out.find("hunter2"), std::string::npos) << out;
}

}  // namespace
}  // namespace vvt::integration
