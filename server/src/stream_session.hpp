#pragma once
// One live-stream subscriber's WebSocket (/api/v1/stream?ticket=T). It reads subscribe and
// unsubscribe frames and, every 100 ms, sends what its buffer (StreamSubscriber) collected per
// bench, one frame per run of contiguous ticks and only when the previous write has finished, so
// that a slow reader gets coalesced frames; every second it sends each bench's live status.

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <set>
#include <string>

#include "agent_hub.hpp"
#include "connection_gate.hpp"
#include "stream_hub.hpp"

namespace vvt::server {

class StreamSession final : public std::enable_shared_from_this<StreamSession> {
 public:
  static constexpr std::chrono::milliseconds kFrameInterval{100};
  static constexpr std::size_t kMaxSubscriptions = 256;

  // `ticket`: the connection's place under the caps, given back when the session ends.
  StreamSession(boost::beast::tcp_stream stream, StreamHub& streams, AgentHub& agents,
                std::unique_ptr<ConnectionGate::Ticket> ticket);
  ~StreamSession();
  void start(boost::beast::http::request<boost::beast::http::string_body> upgrade);

 private:
  using Ws = boost::beast::websocket::stream<boost::beast::tcp_stream>;
  void on_accept(boost::beast::error_code ec, bool authorised);
  void read();
  void on_read(boost::beast::error_code ec, std::size_t);
  void handle(const std::string& text);
  void on_timer();
  void send(std::string text);
  void write_next();
  void close_now(std::uint16_t code, const std::string& reason);

  std::unique_ptr<ConnectionGate::Ticket> ticket_;  // destroyed after the socket closes
  Ws ws_;
  StreamHub& streams_;
  AgentHub& agents_;
  std::shared_ptr<StreamSubscriber> subscriber_ = std::make_shared<StreamSubscriber>();
  std::set<std::int64_t> benches_;
  boost::beast::flat_buffer buffer_;
  boost::asio::steady_timer timer_;
  std::deque<std::shared_ptr<const std::string>> writes_;
  bool writing_ = false;
  bool closing_ = false;
  std::uint16_t close_code_ = 1000;
  std::string close_reason_;
  int bad_frames_ = 0;
  int ticks_ = 0;
};

}  // namespace vvt::server
