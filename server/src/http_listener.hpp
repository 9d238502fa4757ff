#pragma once
// The listener: accepts connections on a few I/O threads and hands each to an HttpSession. Past
// the connection caps (in all, per client address) a connection gets 503 with Retry-After; accept
// errors such as EMFILE back off instead of spinning.

#include <functional>
#include <memory>
#include <string>

namespace vvt::server {

class Application;
struct ServerConfig;

class HttpListener {
 public:
  HttpListener(Application& app, const ServerConfig& config);
  ~HttpListener();

  int port() const;  // the bound port (useful with port 0)
  // Runs io_threads threads until stop(); SIGINT/SIGTERM call on_signal (once) if set.
  void run(int io_threads, std::function<void()> on_signal);
  // Stops accepting and ends run() once the I/O context is stopped. Thread-safe.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vvt::server
