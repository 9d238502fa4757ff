#pragma once
// A reverse proxy that serves the server under a path prefix, as nginx's `location /vvt/ {
// proxy_pass http://server/; }` does: a request for PREFIX/x goes to the server as /x, anything
// else is answered 404 here and never reaches the server. WebSocket upgrades pass through (after
// the 101 the bytes are piped both ways). targets() lists every request target it received.
// Blocking I/O, a thread per client connection; the destructor shuts every socket down, which
// ends the blocked reads, and joins the threads.

#include <sys/socket.h>

#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace vvt::integration {

class PrefixProxy {
 public:
  PrefixProxy(int target_port, std::string prefix)
      : target_port_(target_port),
        prefix_(std::move(prefix)),
        acceptor_(io_, {boost::asio::ip::make_address("127.0.0.1"), 0}) {
    accept_thread_ = std::thread([this] { accept_loop(); });
  }
  ~PrefixProxy() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
      for (const auto& socket : sockets_) ::shutdown(socket->native_handle(), SHUT_RDWR);
    }
    ::shutdown(acceptor_.native_handle(), SHUT_RDWR);
    accept_thread_.join();
    for (auto& t : threads_) t.join();
  }
  PrefixProxy(const PrefixProxy&) = delete;
  PrefixProxy& operator=(const PrefixProxy&) = delete;

  int port() const { return acceptor_.local_endpoint().port(); }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port()) + prefix_; }
  std::vector<std::string> targets() const {
    std::lock_guard lock(mutex_);
    return targets_;
  }

 private:
  using Socket = boost::asio::ip::tcp::socket;

  void accept_loop() {
    for (;;) {
      auto client = std::make_shared<Socket>(io_);
      boost::system::error_code ec;
      acceptor_.accept(*client, ec);
      std::lock_guard lock(mutex_);
      if (ec || stopping_) return;
      sockets_.push_back(client);
      threads_.emplace_back([this, client] { serve(*client); });
    }
  }

  // Requests of one client connection, in order (keep-alive), until either side closes.
  void serve(Socket& client) {
    namespace http = boost::beast::http;
    boost::beast::flat_buffer from_client, from_server;
    auto upstream = std::make_shared<Socket>(io_);
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      sockets_.push_back(upstream);
    }
    Socket& server = *upstream;
    boost::system::error_code ec;
    server.connect(
        {boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(target_port_)},
        ec);
    if (ec) return close(client);
    for (;;) {
      http::request<http::string_body> request;
      http::read(client, from_client, request, ec);
      if (ec) break;
      const std::string target(request.target());
      {
        std::lock_guard lock(mutex_);
        targets_.push_back(target);
      }
      if (target.rfind(prefix_ + "/", 0) != 0) {
        http::response<http::string_body> refused{http::status::not_found, request.version()};
        refused.set(http::field::content_type, "text/plain");
        refused.body() = "not under " + prefix_ + "\n";
        refused.keep_alive(request.keep_alive());
        refused.prepare_payload();
        http::write(client, refused, ec);
        if (ec || !request.keep_alive()) break;
        continue;
      }
      request.target(target.substr(prefix_.size()));
      const bool upgrade = boost::beast::websocket::is_upgrade(request);
      http::write(server, request, ec);
      if (ec) break;
      http::response_parser<http::string_body> parser;
      parser.body_limit(boost::none);
      if (upgrade) parser.skip(true);  // a 101 has no body; what follows is WebSocket frames
      http::read(server, from_server, parser, ec);
      if (ec) break;
      auto response = parser.release();
      const bool switched = response.result() == http::status::switching_protocols;
      http::write(client, response, ec);
      if (ec) break;
      if (switched) {
        pipe(client, server, from_client, from_server);
        break;
      }
    }
    close(server);
    close(client);
  }

  // Raw bytes both ways after an upgrade (what each side already buffered goes first).
  void pipe(Socket& client, Socket& server, boost::beast::flat_buffer& from_client,
            boost::beast::flat_buffer& from_server) {
    auto one_way = [](Socket& from, Socket& to, boost::beast::flat_buffer& pending) {
      boost::system::error_code ec;
      boost::asio::write(to, pending.data(), ec);
      pending.consume(pending.size());
      std::array<char, 16384> chunk{};
      while (!ec) {
        const std::size_t n = from.read_some(boost::asio::buffer(chunk), ec);
        if (!ec) boost::asio::write(to, boost::asio::buffer(chunk.data(), n), ec);
      }
      ::shutdown(to.native_handle(), SHUT_RDWR);
      ::shutdown(from.native_handle(), SHUT_RDWR);
    };
    std::thread up([&] { one_way(client, server, from_client); });
    one_way(server, client, from_server);
    up.join();
  }

  // Shut down, not closed: the descriptor stays ours until the destructor (no reuse under it).
  void close(Socket& s) {
    boost::system::error_code ignored;
    s.shutdown(Socket::shutdown_both, ignored);
  }

  int target_port_;
  std::string prefix_;
  boost::asio::io_context io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  mutable std::mutex mutex_;
  bool stopping_ = false;
  std::vector<std::shared_ptr<Socket>> sockets_;  // shut down by the destructor: blocked reads end
  std::vector<std::string> targets_;
  std::vector<std::thread> threads_;
  std::thread accept_thread_;
};

}  // namespace vvt::integration
