// The test harness's private PostgreSQL server: it starts as a non-root user, answers on
// loopback, and stops; with the start and stop times (what every PostgreSQL test process pays).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "pg/pg_connection.hpp"
#include "postgres_server.hpp"

namespace vvt::server::pg {
namespace {

int uid_of_process(std::int64_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("Uid:", 0) == 0) return std::stoi(line.substr(4));
  }
  return -1;
}

TEST(PostgresServer, StartsAsNonRootOnLoopbackAndStops) {
  std::string why_not;
  auto server = vvt::testing::PostgresServer::start(&why_not);
  if (!server) GTEST_SKIP() << "PostgreSQL not available: " << why_not;
  std::cout << "[ timing ] PostgreSQL initdb + start: " << server->start_time().count() << " ms\n";
  {
    PgConnection c(server->url());
    EXPECT_EQ(c.query("SELECT current_user").text(0, 0), "vvt");
    EXPECT_EQ(c.query("SELECT host(inet_server_addr())").text(0, 0), "127.0.0.1");
    EXPECT_EQ(c.query("SELECT inet_server_port()").int64(0, 0), server->port());
    const auto backend = c.query("SELECT pg_backend_pid()").int64(0, 0);
    const int uid = uid_of_process(backend);
    EXPECT_GT(uid, 0) << "the server process runs as root (uid " << uid << ")";
    // A database of its own per test.
    PgConnection fresh(server->create_database());
    EXPECT_EQ(fresh.query("SELECT count(*) FROM pg_tables WHERE schemaname = 'public'").int64(0, 0),
              0);
  }
  const auto stop_time = server->stop();
  std::cout << "[ timing ] PostgreSQL stop: " << stop_time.count() << " ms\n";
  EXPECT_THROW(PgConnection(server->url()), PgError) << "still answering after stop()";
  const std::string dir = server->dir();
  EXPECT_TRUE(std::filesystem::exists(dir));
  server.reset();
  EXPECT_FALSE(std::filesystem::exists(dir)) << dir << " left behind";
}

}  // namespace
}  // namespace vvt::server::pg
