#include "websocket_client.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

namespace vvt::client {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {
// The link is given up after this long without a frame from the server (it pings every few
// seconds when idle, and Beast pings it at half this).
constexpr std::chrono::seconds kIdleTimeout{20};
constexpr std::chrono::seconds kCloseTimeout{2};
}  // namespace

// Every operation is asynchronous on a private io_context, run on the calling thread until its
// handler stops it: that gives the synchronous calls their timeouts.
struct WebSocketClient::Impl {
  asio::io_context ioc;
  websocket::stream<beast::tcp_stream> ws{ioc};
  beast::flat_buffer buffer;
  bool reading = false;   // a read is outstanding
  bool received = false;  // ... and has completed (result in read_ec / buffer)
  beast::error_code read_ec;
  bool closed = false;

  // Runs handlers until `done` or the deadline.
  void run_until(const bool& done, Clock::time_point deadline) {
    while (!done && Clock::now() < deadline) {
      ioc.restart();
      ioc.run_until(deadline);
    }
  }
};

WebSocketClient::WebSocketClient(const std::string& host, const std::string& port,
                                 const std::string& target,
                                 std::chrono::milliseconds connect_timeout)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  const auto deadline = Clock::now() + connect_timeout;
  beast::error_code ec;
  tcp::resolver resolver(s.ioc);
  const auto endpoints = resolver.resolve(host, port, ec);
  if (ec) throw ClientError("cannot resolve " + host + ": " + ec.message());
  bool done = false;
  beast::get_lowest_layer(s.ws).expires_after(connect_timeout);
  beast::get_lowest_layer(s.ws).async_connect(endpoints,
                                              [&](beast::error_code e, const tcp::endpoint&) {
                                                ec = e;
                                                done = true;
                                                s.ioc.stop();
                                              });
  s.run_until(done, deadline + std::chrono::seconds(1));
  if (!done || ec) {
    throw ClientError("cannot connect to " + host + ":" + port + ": " +
                      (done ? ec.message() : std::string("timed out")));
  }
  beast::get_lowest_layer(s.ws).expires_never();
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout = connect_timeout;
  timeout.idle_timeout = kIdleTimeout;
  timeout.keep_alive_pings = true;
  s.ws.set_option(timeout);
  s.ws.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
    req.set(beast::http::field::user_agent, "vvt-websocket-client");
  }));
  s.ws.read_message_max(16 << 20);
  done = false;
  websocket::response_type response;
  s.ws.async_handshake(response, host + ":" + port, target, [&](beast::error_code e) {
    ec = e;
    done = true;
    s.ioc.stop();
  });
  s.run_until(done, deadline + std::chrono::seconds(1));
  if (!done || ec) {
    std::string why = done ? ec.message() : std::string("timed out");
    if (response.result_int() != 0) why += " (HTTP " + std::to_string(response.result_int()) + ")";
    throw ClientError("WebSocket upgrade of " + target + " failed: " + why);
  }
  s.ws.text(true);
}

WebSocketClient::~WebSocketClient() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; the socket closes with the stream anyway
  }
}

bool WebSocketClient::is_open() const {
  return !impl_->closed && impl_->ws.is_open();
}

void WebSocketClient::send_text(const std::string& text) {
  Impl& s = *impl_;
  if (s.closed) throw ClientError("the WebSocket is closed");
  bool done = false;
  beast::error_code ec;
  s.ws.async_write(asio::buffer(text), [&](beast::error_code e, std::size_t) {
    ec = e;
    done = true;
    s.ioc.stop();
  });
  s.run_until(done, Clock::now() + kIdleTimeout);
  if (!done || ec) {
    s.closed = true;  // nothing runs the context again: the handler's references stay unused
    throw ClientError("WebSocket write failed: " + (done ? ec.message() : std::string("timeout")));
  }
}

WebSocketClient::Outcome WebSocketClient::receive(std::string& text,
                                                  std::chrono::milliseconds timeout) {
  Impl& s = *impl_;
  if (s.closed) return Outcome::closed;
  if (!s.reading) {
    s.reading = true;
    s.received = false;
    s.ws.async_read(s.buffer, [&s](beast::error_code e, std::size_t) {
      s.read_ec = e;
      s.received = true;
      s.ioc.stop();
    });
  }
  // An unfinished read stays outstanding for the next call: no frame is lost to a timeout.
  s.run_until(s.received, Clock::now() + timeout);
  if (!s.received) return Outcome::timeout;
  s.reading = s.received = false;
  if (s.read_ec) {
    s.closed = true;
    if (s.read_ec == websocket::error::closed) {
      close_code_ = s.ws.reason().code;
      close_reason_ = std::string(s.ws.reason().reason.c_str());
    } else {
      close_code_ = 0;
      close_reason_ = s.read_ec.message();
    }
    return Outcome::closed;
  }
  text = beast::buffers_to_string(s.buffer.data());
  s.buffer.consume(s.buffer.size());
  return Outcome::message;
}

void WebSocketClient::close() {
  Impl& s = *impl_;
  if (s.closed || !s.ws.is_open()) {
    s.closed = true;
    return;
  }
  s.closed = true;
  bool done = false;
  s.ws.async_close(websocket::close_code::normal, [&](beast::error_code) {
    done = true;
    s.ioc.stop();
  });
  s.run_until(done, Clock::now() + kCloseTimeout);
  close_code_ = static_cast<int>(websocket::close_code::normal);
}

}  // namespace vvt::client
