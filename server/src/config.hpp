#pragma once
// vvt-server configuration: defaults, overridden by environment variables (VVT_BIND, VVT_PORT,
// VVT_DB, VVT_WEB_ROOT, VVT_WORKERS, VVT_IO_THREADS, VVT_ADMIN_TOKEN, VVT_MAX_BODY_MB,
// VVT_MAX_CONNECTIONS, VVT_MAX_CONNECTIONS_PER_CLIENT, VVT_JOB_TIME_LIMIT_S, VVT_DRAIN_TIMEOUT_S,
// VVT_LOG_LEVEL, VVT_LOG_FORMAT, ...), overridden by command-line flags (--bind,
// --port, ...).

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "log.hpp"

namespace vvt::server {

// The longest time limit a job may have (a day), from the flag or a request's time_limit_s.
inline constexpr int kMaxJobTimeLimitS = 86400;

struct ServerConfig {
  std::string bind = "127.0.0.1";
  int port = 8080;  // 0: any free port (the chosen one is printed)
  std::string db = "vvtlab.db";
  std::string web_root = "web";
  int workers = 2;     // job worker threads
  int io_threads = 2;  // HTTP threads
  std::string admin_token;
  std::int64_t max_body_bytes = 64LL << 20;  // experiment uploads; JSON bodies: kJsonBodyLimit
  // Open connections, in all and from one client address; past either the server answers 503
  // with Retry-After and closes. The total is lowered to what the open-file limit allows.
  int max_connections = 1024;
  int max_connections_per_client = 256;
  // Margins a controller must keep on every model before it is deployed to a bench.
  double deploy_min_gain_margin_db = 6.0;
  double deploy_min_phase_margin_deg = 30.0;
  // A job's time limit unless its request sets time_limit_s; on SIGTERM, how long running jobs may
  // finish before they are stopped (and marked failed, re-runnable).
  int job_time_limit_s = 600;
  int drain_timeout_s = 20;
  // This server among the replicas sharing one database (its running jobs' lease owner), and how
  // long a running job's lease lasts without a heartbeat before another replica fails it.
  std::string replica_id = "default";
  int job_lease_s = 30;
  // How often an idle job worker asks the database for a queued job (one submitted to another
  // replica); a submit to this replica wakes a worker at once.
  int job_poll_ms = 500;
  // stderr: one line per request, job start and end, failed authentication and error.
  LogLevel log_level = LogLevel::info;
  LogFormat log_format = LogFormat::text;
  // Test hook (VVT_TEST_HOLD_MS only, never a flag, and read only in builds with
  // VVT_FAULT_INJECTION): CSV imports hold their write transaction open and running jobs wait
  // this long (a wait that cancel, the time limit and a drain end), so that tests can act at
  // those moments.
  int test_hold_ms = 0;
  // Test hook (VVT_TEST_CRASH_BEFORE_IDEMPOTENT_COMMIT=1, same builds): an idempotent POST ends
  // the process just before its transaction commits, as a crash there would.
  bool test_crash_before_idempotent_commit = false;
};

// A postgresql:// (or postgres://) URL selects the PostgreSQL backend; anything else in --db is
// the path of a SQLite file.
inline bool is_postgresql_url(const std::string& db) {
  return db.starts_with("postgresql://") || db.starts_with("postgres://");
}

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws ConfigError naming the flag or variable. `getenv` is injectable for tests.
ServerConfig parse_config(const std::vector<std::string>& args,
                          const char* (*getenv_fn)(const char*));

std::string config_usage();

}  // namespace vvt::server
