#pragma once
// A small synchronous WebSocket client (Boost.Beast, ws:// only) for vvtctl stream and tests:
// connect and upgrade, send text frames, receive with a timeout. Pings from the server are
// answered while receiving; a server silent past the idle timeout closes the link.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "http_client.hpp"

namespace vvt::client {

class WebSocketClient {
 public:
  // Connects to host:port and upgrades `target` (e.g. "/api/v1/stream?ticket=T"). Throws
  // ClientError if the connection or the upgrade fails.
  WebSocketClient(const std::string& host, const std::string& port, const std::string& target,
                  std::chrono::milliseconds connect_timeout = std::chrono::seconds(10));
  ~WebSocketClient();
  WebSocketClient(const WebSocketClient&) = delete;
  WebSocketClient& operator=(const WebSocketClient&) = delete;

  // Throws ClientError if the link is closed or the write fails.
  void send_text(const std::string& text);

  enum class Outcome { message, timeout, closed };
  // Waits at most `timeout` for the next message (its text in `text`). After `closed` the link is
  // gone: close_code() and close_reason() say why (code 0 when it broke without a close frame).
  Outcome receive(std::string& text, std::chrono::milliseconds timeout);

  // Sends a close frame (1000) and waits briefly for the server's; idempotent.
  void close();

  bool is_open() const;
  int close_code() const { return close_code_; }
  const std::string& close_reason() const { return close_reason_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int close_code_ = 0;
  std::string close_reason_;
};

}  // namespace vvt::client
