#pragma once
// One bench agent's WebSocket (/api/v1/agents/connect), server side. The upgrade request carries
// the bench's agent token (Authorization: Bearer); hello must follow within 5 s and name the
// token's bench. Then every frame is decoded and checked before anything acts on it: a bad frame
// is answered with an error message (and, where the peer cannot be trusted any more, a close
// code), never stored. Sequenced messages go to the storage writer in order and are acknowledged
// once stored. Heartbeats: Beast's keep-alive pings, the link closed after 2 s of silence.

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "agent_hub.hpp"
#include "agent_repository.hpp"
#include "connection_gate.hpp"
#include "storage_writer.hpp"
#include "stream_hub.hpp"

namespace vvt::server {

struct AgentServices {
  AgentHub& hub;
  StreamHub& streams;
  AgentRepository& repository;
  StorageWriter& writer;
};

class AgentSession final : public AgentConnection,
                           public std::enable_shared_from_this<AgentSession> {
 public:
  static constexpr std::chrono::seconds kHelloTimeout{5};
  static constexpr double kFramesPerSecond = 200.0;  // sustained; bursts up to kFrameBurst
  static constexpr double kFrameBurst = 400.0;
  static constexpr int kMaxBadFrames = 10;

  // `ticket`: the connection's place under the caps, given back when the session ends.
  AgentSession(boost::beast::tcp_stream stream, AgentServices services,
               std::unique_ptr<ConnectionGate::Ticket> ticket);
  void start(boost::beast::http::request<boost::beast::http::string_body> upgrade);

  void deliver(const api::agent::ServerMessage& message) override;
  void close_with(api::agent::CloseCode code, const std::string& reason) override;

 private:
  using Ws = boost::beast::websocket::stream<boost::beast::tcp_stream>;

  void on_accept(boost::beast::error_code ec, std::string token);
  void on_authenticated(std::optional<BenchIdentity> bench);
  void read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void handle(const std::string& text);
  void on_hello(const api::agent::Hello& hello);
  void on_sequenced(api::agent::AgentMessage message);
  void refuse(const std::string& code, const std::string& message,
              std::optional<std::int64_t> seq = std::nullopt);
  void send(const api::agent::ServerMessage& message);
  void send_text(std::string text);
  void write_next();
  void close_now(api::agent::CloseCode code, const std::string& reason);
  void finish();  // the link is gone: leave the hub
  bool within_rate();

  std::unique_ptr<ConnectionGate::Ticket> ticket_;  // destroyed after the socket closes
  Ws ws_;
  AgentServices services_;
  boost::beast::flat_buffer buffer_;
  boost::asio::steady_timer hello_timer_;
  std::deque<std::shared_ptr<const std::string>> writes_;
  bool writing_ = false;
  bool closing_ = false;
  std::optional<boost::beast::websocket::close_reason> pending_close_;
  bool finished_ = false;
  std::optional<BenchIdentity> bench_;
  std::string client_;  // the peer's address, for the log
  bool hello_done_ = false;
  int bad_frames_ = 0;
  double tokens_ = kFrameBurst;
  std::chrono::steady_clock::time_point refill_ = std::chrono::steady_clock::now();
};

}  // namespace vvt::server
