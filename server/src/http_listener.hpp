#pragma once
// The HTTP/1.1 listener: Boost.Beast on Asio, a few I/O threads, keep-alive, body limit (413 before
// the body is read). It converts to and from the transport-neutral Request/Response and calls
// Application::handle. Room for the agent WebSocket (/api/v1/agents/connect): an upgrade request
// can be detected in the session before it reaches the router.

#include <functional>
#include <memory>
#include <string>

namespace vvt::server {

class Application;

class HttpListener {
 public:
  HttpListener(Application& app, const std::string& bind, int port, std::int64_t max_body_bytes);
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
