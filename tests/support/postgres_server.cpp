#include "postgres_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pwd.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace vvt::testing {

namespace fs = std::filesystem;

namespace {

std::string find_pg_bindir() {
  if (const char* env = std::getenv("VVT_PG_BINDIR"); env != nullptr && *env != '\0') {
    return fs::exists(fs::path(env) / "initdb") ? env : "";
  }
  // Debian keeps the server binaries out of PATH, one folder per major version: take the newest.
  std::string best;
  int best_major = -1;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("/usr/lib/postgresql", ec)) {
    const std::string name = entry.path().filename().string();
    const int major = std::atoi(name.c_str());
    if (major > best_major && fs::exists(entry.path() / "bin" / "initdb")) {
      best_major = major;
      best = (entry.path() / "bin").string();
    }
  }
  if (!best.empty()) return best;
  for (const char* dir : {"/usr/bin", "/usr/local/bin", "/usr/local/pgsql/bin"}) {
    if (fs::exists(fs::path(dir) / "initdb") && fs::exists(fs::path(dir) / "pg_ctl")) return dir;
  }
  return "";
}

int free_loopback_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("postgres test server: socket() failed");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    throw std::runtime_error("postgres test server: no free loopback port");
  }
  const int port = ntohs(addr.sin_port);
  ::close(fd);
  return port;
}

std::string read_tail(const std::string& path) {
  std::ifstream in(path);
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  return text.size() > 2000 ? text.substr(text.size() - 2000) : text;
}

// Runs argv (as the postgres user when we are root), output to log; returns the exit status.
int run_pg_tool(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> full;
  if (::geteuid() == 0) full = {"/usr/sbin/runuser", "-u", "postgres", "--"};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : full) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("postgres test server: fork failed");
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

void initdb(const std::string& bindir, const std::string& data, const std::string& log) {
  if (run_pg_tool({bindir + "/initdb", "-D", data, "-U", "vvt", "--auth=trust", "--no-sync",
                   "--encoding=UTF8", "--locale=C"},
                  log) != 0) {
    throw std::runtime_error("postgres test server: initdb failed:\n" + read_tail(log));
  }
}

// An initdb'd cluster that the test processes copy, made once per machine, user and PostgreSQL
// installation under a file lock (ctest runs test processes side by side) and kept in the temp
// folder: $TMP/vvt-pg-cluster-UID-HASH/data, HASH of the bindir and the initdb flags' version.
std::string cached_cluster(const std::string& bindir, const passwd* pg_user) {
  constexpr const char* kFlagsVersion = "1";  // bump when initdb's arguments change
  const auto key = std::hash<std::string>{}(bindir + "|" + kFlagsVersion);
  const fs::path base =
      fs::temp_directory_path() /
      ("vvt-pg-cluster-" + std::to_string(::geteuid()) + "-" + std::to_string(key % 1000000007));
  const std::string lock_path = base.string() + ".lock";
  const int lock = ::open(lock_path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0600);
  if (lock < 0 || ::flock(lock, LOCK_EX) != 0) {
    throw std::runtime_error("postgres test server: cannot lock " + lock_path);
  }
  struct Unlock {
    int fd;
    ~Unlock() { ::close(fd); }
  } unlock{lock};
  if (!fs::exists(base / "ready")) {
    std::error_code ec;
    fs::remove_all(base, ec);  // a half-made one (its maker died)
    fs::create_directory(base);
    if (pg_user != nullptr && ::chown(base.c_str(), pg_user->pw_uid, pg_user->pw_gid) != 0) {
      throw std::runtime_error("postgres test server: cannot chown " + base.string());
    }
    initdb(bindir, (base / "data").string(), (base / "initdb.log").string());
    std::ofstream(base / "ready") << bindir << "\n";
  }
  return (base / "data").string();
}

using Clock = std::chrono::steady_clock;
std::chrono::milliseconds since(Clock::time_point t0) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0);
}

}  // namespace

std::unique_ptr<PostgresServer> PostgresServer::start(std::string* why_not) {
  const auto t0 = Clock::now();
  std::unique_ptr<PostgresServer> s(new PostgresServer());
  s->bindir_ = find_pg_bindir();
  if (s->bindir_.empty()) {
    *why_not =
        "no initdb found (install Debian's postgresql package, or set VVT_PG_BINDIR to the "
        "folder of initdb and pg_ctl)";
    return nullptr;
  }
  const passwd* pg_user = ::geteuid() == 0 ? ::getpwnam("postgres") : nullptr;
  if (::geteuid() == 0 && pg_user == nullptr) {
    *why_not = "running as root and there is no 'postgres' user to run PostgreSQL as";
    return nullptr;
  }
  if (::geteuid() == 0 && !fs::exists("/usr/sbin/runuser")) {
    *why_not = "running as root and /usr/sbin/runuser is missing";
    return nullptr;
  }
  std::string dir_template = (fs::temp_directory_path() / "vvt-pg-XXXXXX").string();
  if (::mkdtemp(dir_template.data()) == nullptr) {
    throw std::runtime_error("postgres test server: mkdtemp failed");
  }
  s->dir_ = dir_template;
  if (pg_user != nullptr && ::chown(s->dir_.c_str(), pg_user->pw_uid, pg_user->pw_gid) != 0) {
    throw std::runtime_error("postgres test server: cannot chown " + s->dir_ + " to postgres");
  }
  const std::string data = s->dir_ + "/data", tool_log = s->dir_ + "/tools.log";
  // A copy of the cached cluster (0.06 s) instead of initdb (0.8 s) in every test process.
  const std::string cached = cached_cluster(s->bindir_, pg_user);
  if (run_pg_tool({"/bin/cp", "-a", cached, data}, tool_log) != 0) {
    std::error_code ec;  // a damaged cache (a temp cleaner): the next start makes it again
    fs::remove(fs::path(cached).parent_path() / "ready", ec);
    throw std::runtime_error("postgres test server: cannot copy " + cached + ":\n" +
                             read_tail(tool_log));
  }
  // The port may be taken between our probe and the server's bind (another test process): retry.
  for (int attempt = 0; attempt < 3 && !s->running_; ++attempt) {
    s->port_ = free_loopback_port();
    const std::string options = "-c listen_addresses=127.0.0.1 -p " + std::to_string(s->port_) +
                                " -k " + s->dir_ +
                                " -c fsync=off -c synchronous_commit=off -c full_page_writes=off";
    s->running_ = run_pg_tool({s->bindir_ + "/pg_ctl", "start", "-w", "-t", "30", "-D", data, "-l",
                               s->dir_ + "/server.log", "-o", options},
                              tool_log) == 0;
  }
  if (!s->running_) {
    throw std::runtime_error("postgres test server: pg_ctl start failed:\n" + read_tail(tool_log) +
                             read_tail(s->dir_ + "/server.log"));
  }
  s->start_watchdog();
  s->start_time_ = since(t0);
  return s;
}

void PostgresServer::start_watchdog() {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("postgres test server: pipe failed");
  static const char* kScript =
      "cat >/dev/null; if [ -d \"$1/data\" ]; then if [ \"$(id -u)\" = 0 ]; then "
      "/usr/sbin/runuser -u postgres -- \"$2/pg_ctl\" stop -m immediate -D \"$1/data\"; else "
      "\"$2/pg_ctl\" stop -m immediate -D \"$1/data\"; fi; fi >/dev/null 2>&1; rm -rf \"$1\"";
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("postgres test server: fork failed");
  if (pid == 0) {
    ::setsid();         // outlives a signal to the test's process group long enough to clean up
    ::dup2(fds[0], 0);  // dup2 clears O_CLOEXEC on the copy; the write end closes at exec
    ::execl("/bin/sh", "sh", "-c", kScript, "vvt-pg-watchdog", dir_.c_str(), bindir_.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[0]);
  watchdog_fd_ = fds[1];
  watchdog_pid_ = pid;
}

PostgresServer* PostgresServer::shared(std::string* why_not) {
  static std::string reason;
  static const std::unique_ptr<PostgresServer> server = start(&reason);
  if (!server) *why_not = reason;
  return server.get();
}

PostgresServer::~PostgresServer() {
  try {
    stop();
  } catch (...) {  // a destructor: the folder is removed regardless
  }
  std::error_code ec;
  if (!dir_.empty()) fs::remove_all(dir_, ec);
  if (watchdog_fd_ >= 0) {
    ::close(watchdog_fd_);  // EOF: the watchdog finds nothing left to do and exits
    int status = 0;
    while (::waitpid(watchdog_pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
}

std::string PostgresServer::url(const std::string& database) const {
  return "postgresql://vvt@127.0.0.1:" + std::to_string(port_) + "/" + database;
}

std::string PostgresServer::create_database() {
  const std::string name = "vvt_test_" + std::to_string(++databases_);
  if (run_pg_tool({bindir_ + "/psql", "-X", "-q", "-v", "ON_ERROR_STOP=1", "-d", url(), "-c",
                   "CREATE DATABASE " + name},
                  dir_ + "/tools.log") != 0) {
    throw std::runtime_error("postgres test server: CREATE DATABASE failed:\n" +
                             read_tail(dir_ + "/tools.log"));
  }
  return url(name);
}

void PostgresServer::exec(const std::string& database_url, const std::string& sql) {
  if (run_pg_tool(
          {bindir_ + "/psql", "-X", "-q", "-v", "ON_ERROR_STOP=1", "-d", database_url, "-c", sql},
          dir_ + "/tools.log") != 0) {
    throw std::runtime_error("postgres test server: psql failed:\n" +
                             read_tail(dir_ + "/tools.log"));
  }
}

std::chrono::milliseconds PostgresServer::stop() {
  if (!running_) return std::chrono::milliseconds{0};
  running_ = false;
  const auto t0 = Clock::now();
  if (run_pg_tool({bindir_ + "/pg_ctl", "stop", "-w", "-m", "fast", "-D", dir_ + "/data"},
                  dir_ + "/tools.log") != 0) {
    throw std::runtime_error("postgres test server: pg_ctl stop failed:\n" +
                             read_tail(dir_ + "/tools.log"));
  }
  return since(t0);
}

}  // namespace vvt::testing
