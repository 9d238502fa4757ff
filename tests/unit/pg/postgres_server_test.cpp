// The test harness's private PostgreSQL server: it starts as a non-root user, answers on
// loopback, and stops; with the start and stop times (what every PostgreSQL test process pays).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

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
  std::cout << "[ timing ] PostgreSQL start (cached cluster copied, pg_ctl start): "
            << server->start_time().count() << " ms\n";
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

// A test process that dies without its destructors (an ASan abort, a ctest timeout) leaves no
// server running and no folder behind.
TEST(PostgresServer, ADyingTestProcessLeavesNoServerBehind) {
  std::string why_not;
  if (!vvt::testing::PostgresServer::start(&why_not)) {
    GTEST_SKIP() << "PostgreSQL not available: " << why_not;
  }
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(fds[0]);
    std::string reason;
    auto server = vvt::testing::PostgresServer::start(&reason);
    const std::string line = server ? std::to_string(server->port()) + " " + server->dir() : "";
    (void)!::write(fds[1], line.data(), line.size());
    ::_exit(0);  // no destructor runs
  }
  ::close(fds[1]);
  char buffer[512] = {};
  const ssize_t n = ::read(fds[0], buffer, sizeof buffer - 1);
  ::close(fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_GT(n, 0) << "the child did not start a server";
  const std::string line(buffer, static_cast<size_t>(n));
  const int port = std::stoi(line.substr(0, line.find(' ')));
  const std::string dir = line.substr(line.find(' ') + 1);
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    gone = !std::filesystem::exists(dir);
    if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(gone) << dir << " still there 10 s after its process died";
  EXPECT_THROW(PgConnection("postgresql://vvt@127.0.0.1:" + std::to_string(port) + "/postgres"),
               PgError)
      << "the server outlived its test process";
}

}  // namespace
}  // namespace vvt::server::pg
