#include "http_listener.hpp"

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <iostream>
#include <thread>
#include <vector>

#include "application.hpp"
#include "problem.hpp"

namespace vvt::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {

// Threads for the offloaded routes (CSV import and export, Bode, validation of models and
// controllers entered by hand).
constexpr int kComputeThreads = 2;

http::response<http::string_body> to_beast(Response&& r, unsigned version, bool keep_alive) {
  http::response<http::string_body> out{static_cast<http::status>(r.status), version};
  out.set(http::field::server, "vvt-server");
  if (!r.content_type.empty()) out.set(http::field::content_type, r.content_type);
  for (auto& [name, value] : r.headers) out.set(name, value);
  out.keep_alive(keep_alive);
  out.body() = std::move(r.body);
  out.prepare_payload();
  return out;
}

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, Application& app, asio::thread_pool& compute, std::int64_t max_body)
      : stream_(std::move(socket)), app_(app), compute_(compute), max_body_(max_body) {}

  void start() {
    asio::dispatch(stream_.get_executor(),
                   beast::bind_front_handler(&Session::read, shared_from_this()));
  }

 private:
  void read() {
    parser_.emplace();
    parser_->body_limit(static_cast<std::uint64_t>(max_body_));
    parser_->header_limit(64 * 1024);
    stream_.expires_after(std::chrono::seconds(60));
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&Session::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == asio::error::operation_aborted) {
      return close();
    }
    if (ec == http::error::body_limit) {
      Response r = problem_response(payload_too_large("the body exceeds the limit of " +
                                                      std::to_string(max_body_ >> 20) + " MiB"),
                                    std::string(parser_->get().target()));
      return write(to_beast(std::move(r), parser_->get().version(), false));
    }
    if (ec) {
      if (ec.category() == http::make_error_code(http::error::bad_target).category()) {
        Response r = problem_response(bad_request("malformed HTTP request: " + ec.message()), "");
        return write(to_beast(std::move(r), 11, false));
      }
      return close();
    }
    auto& in = parser_->get();
    std::map<std::string, std::string> headers;
    for (const auto& field : in) {
      headers[std::string(field.name_string())] = std::string(field.value());
    }
    Request req = make_request(std::string(in.method_string()), std::string(in.target()),
                               std::move(in.body()), std::move(headers));
    const bool keep_alive = in.keep_alive();
    const unsigned version = in.version();
    if (!app_.offloaded(req)) return write(to_beast(app_.handle(req), version, keep_alive));
    // Heavy route: handle it on the compute pool, write the answer back on this session's strand.
    asio::post(compute_, [self = shared_from_this(), req = std::move(req), version, keep_alive] {
      auto response = std::make_shared<Response>(self->app_.handle(req));
      asio::post(self->stream_.get_executor(), [self, response, version, keep_alive] {
        self->write(to_beast(std::move(*response), version, keep_alive));
      });
    });
  }

  void write(http::response<http::string_body>&& response) {
    auto shared = std::make_shared<http::response<http::string_body>>(std::move(response));
    response_ = shared;
    http::async_write(
        stream_, *shared,
        beast::bind_front_handler(&Session::on_write, shared_from_this(), shared->need_eof()));
  }

  void on_write(bool close_after, beast::error_code ec, std::size_t) {
    response_.reset();
    if (ec || close_after) return close();
    read();
  }

  void close() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;
  Application& app_;
  asio::thread_pool& compute_;
  std::int64_t max_body_;
};

}  // namespace

struct HttpListener::Impl {
  Impl(Application& a, std::int64_t max_body) : app(a), acceptor(ioc), max_body_bytes(max_body) {}

  void accept() {
    acceptor.async_accept(asio::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (ec) {
        if (ec == asio::error::operation_aborted || !acceptor.is_open()) return;
      } else {
        std::make_shared<Session>(std::move(socket), app, compute, max_body_bytes)->start();
      }
      accept();
    });
  }

  Application& app;
  asio::io_context ioc;
  tcp::acceptor acceptor;
  std::int64_t max_body_bytes;
  // Runs the offloaded routes (Route::offload). Declared after ioc so that it is joined first:
  // its tasks post their answers to sockets of ioc.
  asio::thread_pool compute{kComputeThreads};
};

HttpListener::HttpListener(Application& app, const std::string& bind, int port,
                           std::int64_t max_body_bytes)
    : impl_(std::make_unique<Impl>(app, max_body_bytes)) {
  const auto address = asio::ip::make_address(bind);
  tcp::endpoint endpoint(address, static_cast<unsigned short>(port));
  impl_->acceptor.open(endpoint.protocol());
  impl_->acceptor.set_option(asio::socket_base::reuse_address(true));
  impl_->acceptor.bind(endpoint);
  impl_->acceptor.listen(asio::socket_base::max_listen_connections);
}

HttpListener::~HttpListener() = default;

int HttpListener::port() const {
  return impl_->acceptor.local_endpoint().port();
}

void HttpListener::run(int io_threads, std::function<void()> on_signal) {
  // Keeps run() going after the acceptor closes, until stop() releases it.
  auto guard = asio::make_work_guard(impl_->ioc);
  std::thread shutdown;
  asio::signal_set signals(impl_->ioc, SIGINT, SIGTERM);
  signals.async_wait([this, on_signal, &shutdown](beast::error_code ec, int) {
    if (ec) return;
    beast::error_code ignored;
    impl_->acceptor.close(ignored);  // stop accepting first
    // The callback may block (waiting for running jobs): run it off the I/O threads, which keep
    // serving open connections meanwhile.
    shutdown = std::thread([this, on_signal] {
      if (on_signal) on_signal();
      stop();
    });
  });
  impl_->accept();
  std::vector<std::thread> threads;
  for (int i = 1; i < io_threads; ++i) threads.emplace_back([this] { impl_->ioc.run(); });
  impl_->ioc.run();
  for (auto& t : threads) t.join();
  if (shutdown.joinable()) shutdown.join();
}

void HttpListener::stop() {
  asio::post(impl_->ioc, [this] {
    beast::error_code ignored;
    impl_->acceptor.close(ignored);
    impl_->ioc.stop();
  });
}

}  // namespace vvt::server
