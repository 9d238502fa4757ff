#pragma once
// Runs the real vvt-agent next to a ServerProcess, a TCP proxy that can cut every link through it
// or blackhole it (the link-loss tests), and a raw WebSocket client for the bad-frame tests.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "server_process.hpp"
#include "test_paths.hpp"

namespace vvt::integration {

// A child process with its stdout and stderr in a log file and extra environment variables:
// the agents, and vvtctl where a test must kill it mid-run.
class ChildProcess {
 public:
  ChildProcess(std::vector<std::string> args, const std::filesystem::path& log,
               const std::map<std::string, std::string>& env = {}) {
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDERR_FILENO);
        dup2(fd, STDOUT_FILENO);
      }
      for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~ChildProcess() { stop(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == 0) return true;
    pid_ = -1;
    return false;
  }
  // SIGTERM, then SIGKILL after 2 s.
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    if (wait_for_exit(pid_, std::chrono::seconds(2), std::chrono::milliseconds(10))) return;
    kill_now();
  }
  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }
  // The exit code, or -1 if it had not ended within the timeout (then it is killed).
  int wait(std::chrono::seconds timeout) {
    if (auto code = wait_for_exit(pid_, timeout, std::chrono::milliseconds(50))) return *code;
    kill_now();
    return -1;
  }

 private:
  pid_t pid_ = -1;
};

class AgentProcess : public ChildProcess {
 public:
  AgentProcess(const std::string& url, const std::string& token, const std::string& bench,
               const std::vector<std::string>& extra, const std::filesystem::path& log)
      : ChildProcess(arguments(url, token, bench, extra), log) {}

 private:
  static std::vector<std::string> arguments(const std::string& url, const std::string& token,
                                            const std::string& bench,
                                            const std::vector<std::string>& extra) {
    std::vector<std::string> args = {VVT_AGENT_PATH, "--server", url,  "--token",
                                     token,          "--bench",  bench};
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
};

// Forwards 127.0.0.1:port() to the target port; cut() drops every open link (both directions) as
// a network failure would. blackhole() is a pulled cable instead: the links stay open but nothing
// more passes, bytes nor closes, and connections made meanwhile lead nowhere; restore() plugs it
// back (the dark links are closed, as the ends' resets would close them, and new links forward
// again). The target can move (a restarted server).
class TcpProxy {
 public:
  explicit TcpProxy(int target_port)
      : target_(target_port), acceptor_(io_, {boost::asio::ip::make_address("127.0.0.1"), 0}) {
    accept();
    thread_ = std::thread([this] { io_.run(); });
  }
  ~TcpProxy() {
    io_.stop();
    if (thread_.joinable()) thread_.join();
  }
  int port() const { return acceptor_.local_endpoint().port(); }
  void retarget(int port) { target_ = port; }
  void cut() {
    boost::asio::post(io_, [this] {
      for (auto& weak : links_) {
        if (auto l = weak.lock()) {
          boost::system::error_code ignored;
          l->a.close(ignored);
          l->b.close(ignored);
        }
      }
      links_.clear();
    });
  }
  void blackhole() {
    boost::asio::post(io_, [this] {
      blackholed_ = true;
      for (auto& weak : links_) {
        if (auto l = weak.lock()) l->dark = true;
      }
    });
  }
  void restore() {
    boost::asio::post(io_, [this] {
      blackholed_ = false;
      std::vector<std::weak_ptr<Link>> kept;
      for (auto& weak : links_) {
        auto l = weak.lock();
        if (!l) continue;
        if (!l->dark) {
          kept.push_back(l);
          continue;
        }
        boost::system::error_code ignored;
        l->a.close(ignored);
        l->b.close(ignored);
      }
      links_ = std::move(kept);
    });
  }

 private:
  struct Link {
    explicit Link(boost::asio::io_context& io) : a(io), b(io) {}
    boost::asio::ip::tcp::socket a, b;
    std::array<char, 16384> ab{}, ba{};
    bool dark = false;  // blackholed: read and discard, pass nothing on (I/O thread only)
  };

  void accept() {
    auto link = std::make_shared<Link>(io_);
    acceptor_.async_accept(link->a, [this, link](boost::system::error_code ec) {
      if (ec) return;
      links_.push_back(link);
      if (blackholed_) {  // the far end is unreachable: the bytes go nowhere
        link->dark = true;
        pump(link, link->a, link->b, link->ab);
        accept();
        return;
      }
      link->b.async_connect(
          {boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(target_.load())},
          [this, link](boost::system::error_code cec) {
            if (cec) {
              boost::system::error_code ignored;
              link->a.close(ignored);
              return;
            }
            pump(link, link->a, link->b, link->ab);
            pump(link, link->b, link->a, link->ba);
          });
      accept();
    });
  }
  void pump(std::shared_ptr<Link> link, boost::asio::ip::tcp::socket& from,
            boost::asio::ip::tcp::socket& to, std::array<char, 16384>& buffer) {
    from.async_read_some(
        boost::asio::buffer(buffer),
        [this, link, &from, &to, &buffer](boost::system::error_code ec, std::size_t n) {
          if (link->dark) {  // a pulled cable passes neither the bytes nor the close
            if (!ec) pump(link, from, to, buffer);
            return;
          }
          if (ec) {
            boost::system::error_code ignored;
            to.close(ignored);
            return;
          }
          boost::asio::async_write(
              to, boost::asio::buffer(buffer.data(), n),
              [this, link, &from, &to, &buffer](boost::system::error_code wec, std::size_t) {
                if (wec) {
                  boost::system::error_code ignored;
                  from.close(ignored);
                  return;
                }
                pump(link, from, to, buffer);
              });
        });
  }

  std::atomic<int> target_;
  boost::asio::io_context io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  std::vector<std::weak_ptr<Link>> links_;
  bool blackholed_ = false;  // I/O thread only
  std::thread thread_;
};

// A synchronous WebSocket client speaking to /api/v1/agents/connect (the bad-frame tests).
class RawAgentSocket {
 public:
  RawAgentSocket(int port, const std::string& token,
                 const std::string& target = "/api/v1/agents/connect")
      : ws_(io_) {
    boost::asio::ip::tcp::resolver resolver(io_);
    boost::asio::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws_.set_option(boost::beast::websocket::stream_base::decorator(
        [token](boost::beast::websocket::request_type& req) {
          if (!token.empty()) req.set(boost::beast::http::field::authorization, "Bearer " + token);
        }));
    ws_.handshake("127.0.0.1", target);
  }
  // Errors (the server closed the link) show in the next receive().
  void send_text(const std::string& text) {
    ws_.text(true);
    boost::beast::error_code ec;
    ws_.write(boost::asio::buffer(text), ec);
  }
  void send_binary(const std::string& data) {
    ws_.binary(true);
    boost::beast::error_code ec;
    ws_.write(boost::asio::buffer(data), ec);
  }
  // The next text frame as JSON, or {"closed": code} when the server closed the link.
  nlohmann::json receive(std::chrono::seconds timeout = std::chrono::seconds(10)) {
    boost::beast::get_lowest_layer(ws_).non_blocking(false);
    timeval tv{static_cast<long>(timeout.count()), 0};
    setsockopt(ws_.next_layer().native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    boost::beast::flat_buffer buffer;
    boost::beast::error_code ec;
    ws_.read(buffer, ec);
    if (ec == boost::beast::websocket::error::closed) {
      return {{"closed", ws_.reason().code}};
    }
    if (ec) return {{"closed", -1}, {"error", ec.message()}};
    return nlohmann::json::parse(boost::beast::buffers_to_string(buffer.data()));
  }
  // Reads until a frame of this type (or the close) arrives.
  nlohmann::json receive_type(const std::string& type) {
    for (int i = 0; i < 50; ++i) {
      auto j = receive();
      if (j.contains("closed") || j.value("type", "") == type) return j;
    }
    return {};
  }

 private:
  boost::asio::io_context io_;
  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_;
};

inline bool wait_until(const std::function<bool()>& done,
                       std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return done();
}

}  // namespace vvt::integration
