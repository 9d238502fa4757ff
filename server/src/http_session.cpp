#include "http_session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <limits>
#include <map>
#include <string>

#include "problem.hpp"
#include "websocket_endpoints.hpp"

namespace vvt::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

namespace {

constexpr std::uint32_t kHeaderLimit = 64 * 1024;
constexpr std::size_t kDrainLimit = 4 << 20;
constexpr std::chrono::seconds kDrainTimeout{2};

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

}  // namespace

HttpSession::HttpSession(tcp::socket socket, Application& app, asio::thread_pool& requests,
                         asio::thread_pool& compute, std::string client,
                         std::unique_ptr<ConnectionGate::Ticket> ticket)
    : stream_(std::move(socket)),
      app_(app),
      requests_(requests),
      compute_(compute),
      ticket_(std::move(ticket)),
      client_(std::move(client)) {}

void HttpSession::start() {
  asio::dispatch(stream_.get_executor(),
                 beast::bind_front_handler(&HttpSession::read_header, shared_from_this()));
}

void HttpSession::refuse_busy() {
  asio::dispatch(stream_.get_executor(), [self = shared_from_this()] {
    Problem busy(503, "busy", "Service unavailable", "too many open connections; retry later");
    busy.headers.emplace_back("Retry-After", "1");
    self->body_unread_ = true;  // the request was never read either
    self->write(self->app_.refuse(self->unread_request(), busy), false);
  });
}

void HttpSession::read_header() {
  parser_.emplace();
  parser_->header_limit(kHeaderLimit);
  // No body limit while the header is read (Beast's default of 1 MiB would refuse a large upload
  // from its Content-Length before it is routed); on_header sets the route's limit. Not
  // boost::none: Beast 1.74 compares the Content-Length with the optional, and any length is
  // greater than none.
  parser_->body_limit(std::numeric_limits<std::uint64_t>::max());
  admission_.reset();
  body_unread_ = false;
  drained_ = 0;
  stream_.expires_after(kHeaderTimeout);
  http::async_read_header(stream_, buffer_, *parser_,
                          beast::bind_front_handler(&HttpSession::on_header, shared_from_this()));
}

Request HttpSession::unread_request() const {
  Request r;
  r.id = generate_request_id();
  r.client = client_;
  return r;
}

Request HttpSession::head_request() const {
  const auto& in = parser_->get();
  std::map<std::string, std::string> headers;
  for (const auto& field : in)
    headers[std::string(field.name_string())] = std::string(field.value());
  Request r = make_request(std::string(in.method_string()), std::string(in.target()), "",
                           std::move(headers));
  r.client = client_;
  return r;
}

void HttpSession::on_header(beast::error_code ec, std::size_t) {
  if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
      ec == asio::error::operation_aborted) {
    return close();
  }
  if (ec) {
    if (ec.category() == http::make_error_code(http::error::bad_target).category()) {
      return write(
          app_.refuse(unread_request(), bad_request("malformed HTTP request: " + ec.message())),
          false);
    }
    return close();
  }
  version_ = parser_->get().version();
  head_ = head_request();
  // A request that has no body to read and is no upgrade (most GETs) is admitted and answered in
  // one task: one trip off the strand instead of two (measured: 15,500 against 21,000 req/s).
  const bool whole = parser_->is_done() && !boost::beast::websocket::is_upgrade(parser_->get());
  const bool keep_alive = parser_->get().keep_alive();
  // Off the I/O thread (authentication may look the token up), back on this session's strand.
  stream_.expires_never();
  asio::post(requests_, [self = shared_from_this(), whole, keep_alive] {
    auto admission = std::make_shared<Admission>(self->app_.admit(self->head_));
    if (whole && !admission->refusal && !Application::offloaded(*admission)) {
      auto response = std::make_shared<Response>(self->app_.respond(self->head_, *admission));
      return asio::post(self->stream_.get_executor(), [self, admission, response, keep_alive] {
        self->admission_ = std::move(*admission);
        self->write(std::move(*response), keep_alive);
      });
    }
    asio::post(self->stream_.get_executor(), [self, admission] {
      self->admission_ = std::move(*admission);
      self->on_admitted();
    });
  });
}

void HttpSession::on_admitted() {
  // Refused from the header alone: the body is never read, so the connection cannot be reused.
  body_unread_ = !parser_->is_done();
  if (admission_->refusal) return write(std::move(*admission_->refusal), false);
  const auto limit = static_cast<std::uint64_t>(admission_->body_limit);
  if (const auto length = parser_->content_length(); length && *length > limit) {
    return write(
        app_.refuse(head_, *admission_,
                    body_over_limit(admission_->body_limit, static_cast<std::int64_t>(*length))),
        false);
  }
  if (admission_->route && !admission_->route->websocket.empty() &&
      boost::beast::websocket::is_upgrade(parser_->get())) {
    // The connection leaves HTTP: the endpoint's session owns the socket, and its place under the
    // connection caps, from here on.
    return start_websocket_session(admission_->route->websocket, std::move(stream_),
                                   parser_->release(), app_, std::move(ticket_));
  }
  parser_->body_limit(limit);  // also bounds a chunked body
  if (parser_->is_done()) return run_handler(std::move(head_));
  if (beast::iequals(parser_->get()[http::field::expect], "100-continue")) {
    // The client waits for this before it sends the body.
    auto go_on =
        std::make_shared<http::response<http::empty_body>>(http::status::continue_, version_);
    in_flight_ = go_on;
    stream_.expires_after(kWriteTimeout);
    return http::async_write(stream_, *go_on,
                             [self = shared_from_this()](beast::error_code wec, std::size_t) {
                               self->in_flight_.reset();
                               if (wec) return self->close();
                               self->read_body();
                             });
  }
  read_body();
}

void HttpSession::read_body() {
  stream_.expires_after(kBodyTimeout);
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&HttpSession::on_body, shared_from_this()));
}

void HttpSession::on_body(beast::error_code ec, std::size_t) {
  if (ec == http::error::body_limit) {
    body_unread_ = true;
    return write(app_.refuse(head_, *admission_, body_over_limit(admission_->body_limit)), false);
  }
  if (ec) return close();
  head_.body = std::move(parser_->get().body());
  run_handler(std::move(head_));
}

void HttpSession::run_handler(Request request) {
  const bool keep_alive = parser_->get().keep_alive();
  // No deadline on the idle socket while the handler runs; the answer is written back on this
  // session's strand, with a write deadline of its own.
  stream_.expires_never();
  auto& pool = Application::offloaded(*admission_) ? compute_ : requests_;
  asio::post(pool, [self = shared_from_this(), request = std::move(request), keep_alive] {
    auto response = std::make_shared<Response>(self->app_.respond(request, *self->admission_));
    asio::post(self->stream_.get_executor(),
               [self, response, keep_alive] { self->write(std::move(*response), keep_alive); });
  });
}

void HttpSession::write(Response&& response, bool keep_alive) {
  auto out = std::make_shared<BeastResponse>(to_beast(std::move(response), version_, keep_alive));
  in_flight_ = out;
  stream_.expires_after(kWriteTimeout);
  http::async_write(
      stream_, *out,
      beast::bind_front_handler(&HttpSession::on_write, shared_from_this(), out->need_eof()));
}

void HttpSession::on_write(bool close_after, beast::error_code ec, std::size_t) {
  in_flight_.reset();
  if (!ec && close_after && body_unread_) return close_after_drain();
  if (ec || close_after) return close();
  read_header();
}

void HttpSession::close_after_drain() {
  beast::error_code ignored;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
  stream_.expires_after(kDrainTimeout);
  drain();
}

void HttpSession::drain() {
  stream_.async_read_some(asio::buffer(drain_buffer_),
                          [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                            self->drained_ += n;
                            if (ec || self->drained_ >= kDrainLimit) return;  // socket closes
                            self->drain();
                          });
}

void HttpSession::close() {
  beast::error_code ignored;
  stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
}

}  // namespace vvt::server
