#include "stream_session.hpp"

#include <boost/asio/post.hpp>
#include <utility>

#include "http_message.hpp"

namespace vvt::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using nlohmann::json;

StreamSession::StreamSession(beast::tcp_stream stream, StreamHub& streams, AgentHub& agents,
                             std::unique_ptr<ConnectionGate::Ticket> ticket)
    : ticket_(std::move(ticket)),
      ws_(std::move(stream)),
      streams_(streams),
      agents_(agents),
      timer_(ws_.get_executor()) {}

StreamSession::~StreamSession() {
  streams_.remove(subscriber_.get());
}

void StreamSession::start(http::request<http::string_body> upgrade) {
  const Request head = make_request("GET", std::string(upgrade.target()));
  const auto ticket = head.query.find("ticket");
  const bool authorised =
      ticket != head.query.end() && streams_.redeem_ticket(ticket->second).has_value();
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout = std::chrono::seconds(5);
  timeout.idle_timeout = std::chrono::seconds(10);
  timeout.keep_alive_pings = true;
  ws_.set_option(timeout);
  ws_.read_message_max(64 * 1024);
  ws_.async_accept(upgrade, [self = shared_from_this(), authorised](beast::error_code ec) {
    self->on_accept(ec, authorised);
  });
}

void StreamSession::on_accept(beast::error_code ec, bool authorised) {
  if (ec) return;
  ws_.text(true);
  if (!authorised) {
    send(json{{"type", "error"},
              {"code", "unauthorized"},
              {"message", "a valid ticket from POST /api/v1/stream/tickets is required"}}
             .dump());
    return close_now(4001, "ticket");
  }
  read();
  timer_.expires_after(kFrameInterval);
  timer_.async_wait([self = shared_from_this()](beast::error_code tec) {
    if (!tec) self->on_timer();
  });
}

void StreamSession::read() {
  ws_.async_read(buffer_, beast::bind_front_handler(&StreamSession::on_read, shared_from_this()));
}

void StreamSession::on_read(beast::error_code ec, std::size_t) {
  if (ec || closing_) {
    timer_.cancel();
    return;
  }
  if (!ws_.got_text()) {
    send(json{{"type", "error"}, {"code", "binary_frame"}, {"message", "frames must be JSON"}}
             .dump());
    return close_now(1003, "binary frame");
  }
  const std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  handle(text);
  if (!closing_) read();
}

void StreamSession::handle(const std::string& text) {
  const json j = json::parse(text, nullptr, false);
  std::string error;
  if (j.is_discarded() || !j.is_object()) {
    error = "the frame is not a JSON object";
  } else if (!j.contains("type") || !j["type"].is_string()) {
    error = "type: missing";
  } else if (j["type"] != "subscribe" && j["type"] != "unsubscribe") {
    error = "type: expected subscribe or unsubscribe";
  } else if (!j.contains("benches") || !j["benches"].is_array()) {
    error = "benches: expected an array of bench ids";
  } else if (j.contains("telemetry") &&
             (!j["telemetry"].is_boolean() || j["type"] != "subscribe")) {
    error = "telemetry: expected a boolean, on subscribe only";
  } else {
    for (const auto& id : j["benches"]) {
      if (!id.is_number_integer() || id.get<std::int64_t>() < 1) {
        error = "benches: expected positive integers";
        break;
      }
    }
  }
  if (error.empty() && j["type"] == "subscribe" &&
      benches_.size() + j["benches"].size() > kMaxSubscriptions) {
    error = "benches: at most 256 subscriptions";
  }
  if (!error.empty()) {
    send(json{{"type", "error"}, {"code", "invalid_field"}, {"message", error}}.dump());
    if (++bad_frames_ > 10) close_now(1008, "too many invalid frames");
    return;
  }
  // telemetry false: the bench's status only, once a second (a list of benches needs no samples).
  const bool telemetry = j.value("telemetry", true);
  for (const auto& id : j["benches"]) {
    const auto bench = id.get<std::int64_t>();
    if (j["type"] == "subscribe") {
      benches_.insert(bench);
      if (telemetry) {
        streams_.subscribe(subscriber_, bench);
      } else {
        streams_.unsubscribe(subscriber_.get(), bench);
      }
    } else {
      benches_.erase(bench);
      streams_.unsubscribe(subscriber_.get(), bench);
    }
  }
}

void StreamSession::on_timer() {
  if (closing_) return;
  // A write still in progress: keep collecting (the buffer coalesces), send next time.
  if (!writing_) {
    for (auto& [bench, p] : subscriber_->take()) {
      std::int64_t dropped = p.dropped;  // before the first frame
      for (const auto& telemetry : p.frames) {
        json frame = api::agent::telemetry_to_json(telemetry);
        frame["bench_id"] = bench;
        frame["dropped"] = std::exchange(dropped, 0);
        send(frame.dump());
      }
    }
    if (++ticks_ % 10 == 0) {
      for (auto bench : benches_) {
        send(json{{"type", "bench_status"}, {"bench_id", bench}, {"live", agents_.live(bench)}}
                 .dump());
      }
    }
  }
  timer_.expires_after(kFrameInterval);
  timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (!ec) self->on_timer();
  });
}

void StreamSession::send(std::string text) {
  if (closing_) return;
  writes_.push_back(std::make_shared<const std::string>(std::move(text)));
  if (!writing_) write_next();
}

void StreamSession::write_next() {
  if (writes_.empty()) {
    writing_ = false;
    if (closing_) {
      ws_.async_close(
          websocket::close_reason(static_cast<websocket::close_code>(close_code_), close_reason_),
          [self = shared_from_this()](beast::error_code) {});
    }
    return;
  }
  writing_ = true;
  auto frame = writes_.front();
  ws_.async_write(asio::buffer(*frame),
                  [self = shared_from_this(), frame](beast::error_code ec, std::size_t) {
                    self->writes_.pop_front();
                    if (ec) {
                      self->writes_.clear();
                      self->writing_ = false;
                      self->closing_ = true;
                      self->timer_.cancel();
                      return;
                    }
                    self->write_next();
                  });
}

void StreamSession::close_now(std::uint16_t code, const std::string& reason) {
  if (closing_) return;
  timer_.cancel();
  closing_ = true;
  close_code_ = code;
  close_reason_ = reason;
  if (!writing_) write_next();  // else after the queued error message
}

}  // namespace vvt::server
