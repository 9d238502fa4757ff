#include "config.hpp"

#include <charconv>
#include <fstream>
#include <iterator>
#include <map>

#include "test_hooks.hpp"  // generated: VVT_SERVER_TEST_HOOKS

namespace vvt::server {

namespace {

std::int64_t parse_int(const std::string& text, const std::string& what, std::int64_t lo,
                       std::int64_t hi) {
  std::int64_t v = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || ptr != text.data() + text.size() || v < lo || v > hi) {
    throw ConfigError(what + ": '" + text + "' is not an integer in [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "]");
  }
  return v;
}

std::string read_secret_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(what + ": cannot read '" + path + "'");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) {
    text.pop_back();
  }
  if (text.empty()) throw ConfigError(what + ": '" + path + "' is empty");
  return text;
}

void apply(ServerConfig& c, const std::string& key, const std::string& value,
           const std::string& what) {
  if (key == "bind") {
    if (value.empty()) throw ConfigError(what + ": empty address");
    c.bind = value;
  } else if (key == "port") {
    c.port = static_cast<int>(parse_int(value, what, 0, 65535));
  } else if (key == "db") {
    if (value.empty()) throw ConfigError(what + ": empty path");
    c.db = value;
  } else if (key == "web-root") {
    c.web_root = value;
  } else if (key == "workers") {
    c.workers = static_cast<int>(parse_int(value, what, 1, 64));
  } else if (key == "io-threads") {
    c.io_threads = static_cast<int>(parse_int(value, what, 1, 64));
  } else if (key == "admin-token") {
    if (!value.empty() && value.size() < 16) {
      throw ConfigError(what + ": the admin token must have at least 16 characters");
    }
    c.admin_token = value;
  } else if (key == "admin-token-file") {
    // A secret mounted as a file (compose, systemd credentials) keeps the token off `ps`.
    apply(c, "admin-token", read_secret_file(value, what), what);
  } else if (key == "max-body-mb") {
    c.max_body_bytes = parse_int(value, what, 1, 4096) << 20;
  } else if (key == "max-connections") {
    c.max_connections = static_cast<int>(parse_int(value, what, 1, 1000000));
  } else if (key == "max-connections-per-client") {
    c.max_connections_per_client = static_cast<int>(parse_int(value, what, 1, 1000000));
  } else if (key == "job-time-limit-s") {
    c.job_time_limit_s = static_cast<int>(parse_int(value, what, 1, kMaxJobTimeLimitS));
  } else if (key == "drain-timeout-s") {
    c.drain_timeout_s = static_cast<int>(parse_int(value, what, 0, 3600));
  } else if (key == "deploy-min-gain-margin-db") {
    c.deploy_min_gain_margin_db = static_cast<double>(parse_int(value, what, 0, 60));
  } else if (key == "deploy-min-phase-margin-deg") {
    c.deploy_min_phase_margin_deg = static_cast<double>(parse_int(value, what, 0, 90));
  } else if (key == "replica-id") {
    const bool ok = !value.empty() && value.size() <= 64 &&
                    value.find_first_not_of(
                        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                        "0123456789._-") == std::string::npos;
    if (!ok)
      throw ConfigError(what + ": '" + value + "' is not 1..64 characters of [A-Za-z0-9._-]");
    c.replica_id = value;
  } else if (key == "job-lease-s") {
    c.job_lease_s = static_cast<int>(parse_int(value, what, 2, 3600));
  } else if (key == "job-poll-ms") {
    c.job_poll_ms = static_cast<int>(parse_int(value, what, 10, 60000));
  } else if (key == "log-level") {
    try {
      c.log_level = parse_log_level(value);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(what + ": " + e.what());
    }
  } else if (key == "log-format") {
    try {
      c.log_format = parse_log_format(value);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(what + ": " + e.what());
    }
  } else {
    throw ConfigError("unknown option --" + key);
  }
}

}  // namespace

ServerConfig parse_config(const std::vector<std::string>& args,
                          const char* (*getenv_fn)(const char*)) {
  ServerConfig c;
  static const std::map<std::string, std::string> kEnv = {
      {"VVT_BIND", "bind"},
      {"VVT_PORT", "port"},
      {"VVT_DB", "db"},
      {"VVT_WEB_ROOT", "web-root"},
      {"VVT_WORKERS", "workers"},
      {"VVT_IO_THREADS", "io-threads"},
      {"VVT_ADMIN_TOKEN", "admin-token"},
      {"VVT_ADMIN_TOKEN_FILE", "admin-token-file"},
      {"VVT_MAX_BODY_MB", "max-body-mb"},
      {"VVT_MAX_CONNECTIONS", "max-connections"},
      {"VVT_MAX_CONNECTIONS_PER_CLIENT", "max-connections-per-client"},
      {"VVT_DEPLOY_MIN_GAIN_MARGIN_DB", "deploy-min-gain-margin-db"},
      {"VVT_DEPLOY_MIN_PHASE_MARGIN_DEG", "deploy-min-phase-margin-deg"},
      {"VVT_JOB_TIME_LIMIT_S", "job-time-limit-s"},
      {"VVT_DRAIN_TIMEOUT_S", "drain-timeout-s"},
      {"VVT_LOG_LEVEL", "log-level"},
      {"VVT_REPLICA_ID", "replica-id"},
      {"VVT_JOB_LEASE_S", "job-lease-s"},
      {"VVT_JOB_POLL_MS", "job-poll-ms"},
      {"VVT_LOG_FORMAT", "log-format"}};
  for (const auto& [variable, key] : kEnv) {
    if (const char* v = getenv_fn(variable.c_str())) apply(c, key, v, variable);
  }
#if VVT_SERVER_TEST_HOOKS
  if (const char* v = getenv_fn("VVT_TEST_HOLD_MS")) {
    c.test_hold_ms = static_cast<int>(parse_int(v, "VVT_TEST_HOLD_MS", 0, 600000));
  }
  if (const char* v = getenv_fn("VVT_TEST_CRASH_BEFORE_IDEMPOTENT_COMMIT")) {
    c.test_crash_before_idempotent_commit = std::string(v) == "1";
  }
#endif
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg.rfind("--", 0) != 0) throw ConfigError("unexpected argument '" + arg + "'");
    std::string key = arg.substr(2);
    std::string value;
    if (auto eq = key.find('='); eq != std::string::npos) {
      value = key.substr(eq + 1);
      key.resize(eq);
    } else if (i + 1 < args.size()) {
      value = args[++i];
    } else {
      throw ConfigError("option --" + key + " needs a value");
    }
    apply(c, key, value, "--" + key);
  }
  return c;
}

std::string config_usage() {
  return "usage: vvt-server [--bind ADDR] [--port N] [--db FILE|postgresql://USER@HOST:PORT/DB]\n"
         "                  [--web-root DIR] [--workers N]\n"
         "                  [--io-threads N] [--admin-token T | --admin-token-file F]\n"
         "                  [--max-body-mb M]\n"
         "                  [--max-connections N] [--max-connections-per-client N]\n"
         "                  [--deploy-min-gain-margin-db 6] [--deploy-min-phase-margin-deg 30]\n"
         "                  [--job-time-limit-s 600] [--drain-timeout-s 20]\n"
         "                  [--log-level debug|info|warn|error|off] [--log-format text|json]\n"
         "                  [--replica-id default] [--job-lease-s 30] [--job-poll-ms 500]\n"
         "Each flag may also come from the environment: VVT_BIND, VVT_PORT, VVT_DB, VVT_WEB_ROOT,\n"
         "VVT_WORKERS, VVT_IO_THREADS, VVT_ADMIN_TOKEN, VVT_ADMIN_TOKEN_FILE, VVT_MAX_BODY_MB, "
         "VVT_MAX_CONNECTIONS,\n"
         "VVT_MAX_CONNECTIONS_PER_CLIENT, VVT_DEPLOY_MIN_GAIN_MARGIN_DB, "
         "VVT_DEPLOY_MIN_PHASE_MARGIN_DEG,\n"
         "VVT_JOB_TIME_LIMIT_S, VVT_DRAIN_TIMEOUT_S, VVT_LOG_LEVEL, VVT_LOG_FORMAT,\n"
         "VVT_REPLICA_ID, VVT_JOB_LEASE_S, VVT_JOB_POLL_MS (flags win).\n"
         "The log goes to stderr, one line per request (with its X-Request-Id), job and error.\n";
}

}  // namespace vvt::server
