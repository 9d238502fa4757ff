#pragma once
// Spawns the real vvt-server on 127.0.0.1 with --port 0 and learns the port from its first stdout
// line. Also: a temporary directory, a content dump of the database file (for "nothing changed"
// checks) and running vvtctl.

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <regex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "http_client.hpp"
#include "test_paths.hpp"

namespace vvt::integration {

inline const std::string kAdminToken = "integration-admin-token-0123456789";

inline std::filesystem::path temp_dir() {
  std::random_device rd;
  auto dir = std::filesystem::temp_directory_path() /
             ("vvt-integration-" + std::to_string(rd()) + std::to_string(rd()));
  std::filesystem::create_directories(dir);
  return dir;
}

// Polls a child until it exits: its exit code (-1 if killed by a signal), or nullopt if it is still
// running when the timeout passes. Clears pid once it has been reaped.
inline std::optional<int> wait_for_exit(pid_t& pid, std::chrono::milliseconds timeout,
                                        std::chrono::milliseconds poll) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (pid > 0 && std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      pid = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    std::this_thread::sleep_for(poll);
  }
  return std::nullopt;
}

class ServerProcess {
 public:
  // stderr_path: where the server's log goes ("" leaves it on the test's stderr).
  ServerProcess(const std::string& db, std::map<std::string, std::string> env = {},
                std::vector<std::string> extra_args = {}, const std::string& stderr_path = "") {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe failed");
    std::vector<std::string> args = {VVT_SERVER_PATH,
                                     "--bind",
                                     "127.0.0.1",
                                     "--port",
                                     "0",
                                     "--db",
                                     db,
                                     "--admin-token",
                                     kAdminToken,
                                     "--web-root",
                                     std::string(VVT_SOURCE_DIR) + "/web"};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      close(out[1]);
      if (!stderr_path.empty()) {
        const int log = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (log < 0) _exit(126);
        dup2(log, STDERR_FILENO);
        close(log);
      }
      for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    stdout_fd_ = out[0];
    // Generous: the machine may be loaded.
    const std::string line = read_line(std::chrono::seconds(120));
    std::smatch m;
    if (!std::regex_search(line, m, std::regex(R"(listening on 127\.0\.0\.1:(\d+))"))) {
      kill_now();
      throw std::runtime_error("vvt-server did not start: '" + line + "'");
    }
    port_ = std::stoi(m[1]);
    start_line_ = line;
  }
  ~ServerProcess() {
    if (pid_ > 0) kill_now();
    if (stdout_fd_ >= 0) close(stdout_fd_);
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int port() const { return port_; }
  const std::string& start_line() const { return start_line_; }  // "vvt-server listening on ..."
  pid_t pid() const { return pid_; }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }
  client::HttpClient client(const std::string& token = kAdminToken) const {
    return client::HttpClient(url(), token, std::chrono::seconds(120));
  }

  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  // Waits for the server to end by itself: its exit code, or nullopt if it still runs.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    return wait_for_exit(pid_, timeout, std::chrono::milliseconds(20));
  }
  // SIGTERM and wait; returns the exit status (or -1 if it had to be killed).
  int terminate(std::chrono::seconds timeout = std::chrono::seconds(120)) {
    ::kill(pid_, SIGTERM);
    if (auto code = wait_for_exit(pid_, timeout, std::chrono::milliseconds(20))) return *code;
    kill_now();
    return -1;
  }

 private:
  std::string read_line(std::chrono::seconds timeout) {
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{stdout_fd_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char c = 0;
      if (read(stdout_fd_, &c, 1) != 1) break;
      if (c == '\n') return line;
      line += c;
    }
    return line;
  }

  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int port_ = 0;
  std::string start_line_;
};

// Every row of every table, in a stable order, as text: equal dumps mean equal content.
inline std::string dump_database(const std::string& path) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    throw std::runtime_error("cannot open " + path);
  }
  std::string out;
  std::vector<std::string> tables;
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db, "SELECT name, sql FROM sqlite_master ORDER BY type, name", -1, &s,
                     nullptr);
  while (sqlite3_step(s) == SQLITE_ROW) {
    const auto* name = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    const auto* sql = reinterpret_cast<const char*>(sqlite3_column_text(s, 1));
    out += std::string("schema ") + name + ": " + (sql ? sql : "") + "\n";
    if (sql && std::string(sql).rfind("CREATE TABLE", 0) == 0) tables.emplace_back(name);
  }
  sqlite3_finalize(s);
  for (const auto& table : tables) {
    sqlite3_prepare_v2(db, ("SELECT * FROM \"" + table + "\" ORDER BY 1, 2").c_str(), -1, &s,
                       nullptr);
    while (sqlite3_step(s) == SQLITE_ROW) {
      out += table + ":";
      for (int i = 0; i < sqlite3_column_count(s); ++i) {
        const void* blob = sqlite3_column_blob(s, i);
        const int n = sqlite3_column_bytes(s, i);
        out += " |";
        if (blob) out.append(static_cast<const char*>(blob), static_cast<size_t>(n));
        out += "| type" + std::to_string(sqlite3_column_type(s, i));
      }
      out += "\n";
    }
    sqlite3_finalize(s);
  }
  sqlite3_close(db);
  return out;
}

// Runs a command, returns (exit code, stdout).
inline std::pair<int, std::string> run_command(const std::string& command) {
  std::string out;
  FILE* p = popen(command.c_str(), "r");
  if (!p) return {-1, ""};
  char buffer[4096];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, p)) > 0) out.append(buffer, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// Polls a job until it has finished (or the timeout passes); returns its JSON.
inline nlohmann::json wait_for_job(client::HttpClient& c, std::int64_t id,
                                   std::chrono::seconds timeout = std::chrono::seconds(600)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  nlohmann::json job;
  while (std::chrono::steady_clock::now() < deadline) {
    job = c.get("/api/v1/jobs/" + std::to_string(id)).json();
    const std::string status = job.value("status", "");
    if (status == "succeeded" || status == "failed" || status == "cancelled") return job;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return job;
}

}  // namespace vvt::integration
