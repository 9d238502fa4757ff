#pragma once
// A private PostgreSQL server for the tests: a copy of a cluster (initdb'd once per machine, kept
// in the temp folder) started by pg_ctl in a temporary folder, listening on 127.0.0.1 on a free
// port (and on a unix socket in that folder), trust authentication for the superuser "vvt",
// stopped and the folder removed by the destructor. As root (here and in CI) the
// PostgreSQL binaries run as the `postgres` system user that Debian's package creates, since
// PostgreSQL refuses to run as root. Fast-and-unsafe settings (fsync off): test data only.
//
// The binaries come from $VVT_PG_BINDIR, else the newest /usr/lib/postgresql/N/bin, else PATH.

#include <chrono>
#include <memory>
#include <string>

namespace vvt::testing {

class PostgresServer {
 public:
  // Starts a server; nullptr with *why_not set when PostgreSQL is not installed (a test then
  // skips). Throws std::runtime_error when it is installed but does not start (a real failure).
  static std::unique_ptr<PostgresServer> start(std::string* why_not);
  // One server per test process, started on first use (ctest runs each test in its own process).
  // nullptr with *why_not set as for start().
  static PostgresServer* shared(std::string* why_not);

  ~PostgresServer();
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  int port() const { return port_; }
  const std::string& dir() const { return dir_; }  // removed by the destructor
  // postgresql://vvt@127.0.0.1:PORT/DB
  std::string url(const std::string& database = "postgres") const;
  // A new empty database with a name unique in this server; returns its URL.
  std::string create_database();
  // Runs SQL (psql) on the database at url, a URL of this server; std::runtime_error if it fails.
  void exec(const std::string& url, const std::string& sql);
  std::chrono::milliseconds start_time() const { return start_time_; }
  // Stops the server (pg_ctl stop -m fast) and returns how long that took; idempotent.
  std::chrono::milliseconds stop();

 private:
  PostgresServer() = default;
  // A child that stops the server and removes the folder when this process dies without the
  // destructor (an ASan abort, a ctest timeout): it waits for EOF on a pipe only we hold.
  void start_watchdog();
  std::string bindir_, dir_;
  int watchdog_fd_ = -1;
  int watchdog_pid_ = -1;
  int port_ = 0;
  int databases_ = 0;
  bool running_ = false;
  std::chrono::milliseconds start_time_{0};
};

}  // namespace vvt::testing

// Skips the test with the reason when PostgreSQL is not installed; else `var` is the shared server.
#define VVT_REQUIRE_POSTGRES(var)                                                                 \
  std::string vvt_pg_why_not_;                                                                    \
  ::vvt::testing::PostgresServer* var = ::vvt::testing::PostgresServer::shared(&vvt_pg_why_not_); \
  if (var == nullptr) GTEST_SKIP() << "PostgreSQL not available: " << vvt_pg_why_not_
