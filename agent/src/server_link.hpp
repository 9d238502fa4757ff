#pragma once
// The agent's WebSocket link to vvt-server (Boost.Beast, one network thread): connects, sends
// hello, follows the server's commands by posting them to the bench's BenchSlot, and sends what
// the loop produced (through the Outbox) every 50 ms and a status every second. Heartbeats are
// WebSocket pings (Beast's keep-alive: a ping after 1 s of silence, the link closed after 2 s). On
// any error it moves on to the next of the server replicas (ServerRotation: round robin, backoff
// 0.2 s doubling to 5 s per pass over the list) with +-25 % jitter. Whichever replica it reaches,
// the welcome's last_seq says what that server stored, and the outbox resends what follows. It
// reaches the control loop only through the slot, whichever scheduler ticks it.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "bench_slot.hpp"
#include "outbox.hpp"
#include "server_rotation.hpp"
#include "server_url.hpp"

namespace vvt::agent {

struct LinkOptions {
  std::vector<ServerUrl> servers = {ServerUrl{"127.0.0.1", "8080"}};  // replicas, in order
  std::string token;
  std::string bench;
  std::string driver = "sim";
  double period_s = 0.005;
  std::chrono::milliseconds flush_interval{50};
  std::chrono::milliseconds status_interval{1000};
  std::size_t window = 256;              // unacknowledged reliable frames in flight
  std::optional<std::string> spool_dir;  // beyond spool_after messages in memory, files there
  std::size_t spool_after = 20000;
};

class ServerLink {
 public:
  ServerLink(boost::asio::io_context& io, LinkOptions options, BenchSlot& slot,
             std::vector<std::string> capabilities);

  void start();
  // Sends what is left (best effort within the deadline), closes the link, stops the timers.
  void shutdown(std::chrono::milliseconds deadline);

  bool connected() const { return welcomed_; }
  const Outbox& outbox() const { return outbox_; }
  std::int64_t connects() const { return connects_; }
  const ServerUrl& server() const { return options_.servers[rotation_.current()]; }
  std::int64_t failovers() const { return rotation_.failovers(); }

 private:
  using Ws = boost::beast::websocket::stream<boost::beast::tcp_stream>;

  void connect();
  void on_resolve(boost::beast::error_code ec, boost::asio::ip::tcp::resolver::results_type r);
  void on_connect(boost::beast::error_code ec);
  void on_handshake(boost::beast::error_code ec);
  void read();
  void on_read(boost::beast::error_code ec, std::size_t);
  void handle(const std::string& text);
  void send(std::string text);
  void write_next();
  void on_write(boost::beast::error_code ec, std::size_t);
  void fail(const std::string& what, boost::beast::error_code ec);
  std::chrono::milliseconds schedule_reconnect(std::chrono::milliseconds nominal);  // jittered
  void on_flush_timer();
  void on_status_timer();
  void pump();  // loop output -> outbox -> link

  boost::asio::io_context& io_;
  LinkOptions options_;
  BenchSlot& slot_;
  std::vector<std::string> capabilities_;
  boost::asio::ip::tcp::resolver resolver_;
  std::shared_ptr<Ws> ws_;  // handlers hold it: a replaced stream lives until its ops end
  boost::beast::flat_buffer buffer_;
  std::deque<std::shared_ptr<const std::string>> write_queue_;  // front: being written
  bool writing_ = false;
  bool open_ = false;      // handshake done
  bool welcomed_ = false;  // welcome received: reliable frames may flow
  bool stopping_ = false;
  std::uint64_t generation_ = 0;  // of the current connection attempt
  Outbox outbox_;
  boost::asio::steady_timer flush_timer_, status_timer_, reconnect_timer_;
  ServerRotation rotation_;
  std::mt19937 random_{std::random_device{}()};
  std::int64_t connects_ = 0;
};

}  // namespace vvt::agent
