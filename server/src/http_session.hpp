#pragma once
// One HTTP/1.1 connection (Boost.Beast): reads a request's header, lets Application::admit route
// and authenticate it and choose the body limit, then reads the body (or answers 401/403/404/405/
// 413 without reading it and closes), runs the handler and writes the answer. Every phase has its
// own deadline. Keep-alive. The I/O threads only move bytes: admission (a token lookup is SQL) and
// handlers run on the request pool, offloaded routes (heavy numerics, bulk CSV) on the compute
// pool, so that neither an import nor a slow query holds up another connection.

#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <memory>
#include <optional>

#include "application.hpp"
#include "connection_gate.hpp"

namespace vvt::server {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  // The whole header (also the wait for the next request on a kept-alive connection).
  static constexpr std::chrono::seconds kHeaderTimeout{30};
  static constexpr std::chrono::seconds kBodyTimeout{120};
  static constexpr std::chrono::seconds kWriteTimeout{60};

  HttpSession(boost::asio::ip::tcp::socket socket, Application& app,
              boost::asio::thread_pool& requests, boost::asio::thread_pool& compute,
              std::string client, std::unique_ptr<ConnectionGate::Ticket> ticket);

  void start();
  // Answers 503 with Retry-After and closes: the connection caps are reached.
  void refuse_busy();

 private:
  using Parser = boost::beast::http::request_parser<boost::beast::http::string_body>;
  using BeastResponse = boost::beast::http::response<boost::beast::http::string_body>;

  void read_header();
  void on_header(boost::beast::error_code ec, std::size_t);
  void on_admitted();
  void read_body();
  void on_body(boost::beast::error_code ec, std::size_t);
  void run_handler(Request request);
  void write(Response&& response, bool keep_alive);
  void on_write(bool close_after, boost::beast::error_code ec, std::size_t);
  void close();
  // After a refusal whose body was not read: stop sending, then discard what the client still
  // sends for a short while, so that it reads the answer instead of a connection reset.
  void close_after_drain();
  void drain();

  Request head_request() const;    // method, target and headers of the parsed header
  Request unread_request() const;  // for an answer before any header was read: an id, the peer

  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<Parser> parser_;
  Request head_;  // the request being read: its header, then its body
  std::optional<Admission> admission_;
  std::shared_ptr<void> in_flight_;  // the response being written, or the 100 Continue
  Application& app_;
  boost::asio::thread_pool& requests_;
  boost::asio::thread_pool& compute_;
  std::unique_ptr<ConnectionGate::Ticket> ticket_;
  std::string client_;  // the peer's address, for the log
  unsigned version_ = 11;
  bool body_unread_ = false;  // the answer refuses a body that was not read
  std::size_t drained_ = 0;
  std::array<char, 16 * 1024> drain_buffer_{};
};

}  // namespace vvt::server
