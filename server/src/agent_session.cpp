#include "agent_session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>

#include "auth.hpp"
#include "database.hpp"
#include "log.hpp"

namespace vvt::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace aa = api::agent;
using aa::CloseCode;

AgentSession::AgentSession(beast::tcp_stream stream, AgentServices services,
                           std::unique_ptr<ConnectionGate::Ticket> ticket)
    : ticket_(std::move(ticket)),
      ws_(std::move(stream)),
      services_(services),
      hello_timer_(ws_.get_executor()),
      client_(ticket_ ? ticket_->client() : std::string("unknown")) {}

void AgentSession::start(http::request<http::string_body> upgrade) {
  std::string token;
  const auto auth = upgrade[http::field::authorization];
  if (auth.size() > 7 && beast::iequals(auth.substr(0, 7), "Bearer ")) {
    token = std::string(auth.substr(7));
  }
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout = std::chrono::seconds(5);
  timeout.idle_timeout = std::chrono::seconds(2);
  timeout.keep_alive_pings = true;
  ws_.set_option(timeout);
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(http::field::server, "vvt-server"); }));
  ws_.read_message_max(aa::kMaxFrameBytes);
  ws_.async_accept(upgrade, [self = shared_from_this(), token](beast::error_code ec) {
    self->on_accept(ec, token);
  });
}

void AgentSession::on_accept(beast::error_code ec, std::string token) {
  if (ec) return finish();
  ws_.text(true);
  hello_timer_.expires_after(kHelloTimeout);
  hello_timer_.async_wait([self = shared_from_this()](beast::error_code tec) {
    if (!tec && !self->hello_done_ && !self->closing_) {
      self->close_now(CloseCode::hello_timeout, "no hello within 5 s");
    }
  });
  if (token.empty()) return close_now(CloseCode::unauthorized, "no bench agent token");
  // The lookup is SQL: the storage thread does it, the answer comes back on this strand.
  services_.writer.post([self = shared_from_this(), hash = sha256_hex(token)] {
    std::optional<BenchIdentity> bench;
    try {
      bench = self->services_.repository.bench_by_token_hash(hash);
    } catch (const std::exception& e) {
      log_event(LogLevel::error, "agent_auth_error", {{"error", e.what()}});
    }
    asio::dispatch(self->ws_.get_executor(), [self, bench] { self->on_authenticated(bench); });
  });
}

void AgentSession::on_authenticated(std::optional<BenchIdentity> bench) {
  if (closing_) return;
  if (!bench) {
    log_event(LogLevel::warn, "auth_failed",
              {{"client", client_},
               {"route", "/api/v1/agents/connect"},
               {"reason", "unknown bench agent token"}});
    return close_now(CloseCode::unauthorized, "unknown bench agent token");
  }
  bench_ = std::move(bench);
  log_event(LogLevel::info, "agent_connected",
            {{"bench", bench_->name}, {"bench_id", bench_->id}, {"client", client_}});
  read();
}

void AgentSession::read() {
  ws_.async_read(buffer_, beast::bind_front_handler(&AgentSession::on_read, shared_from_this()));
}

bool AgentSession::within_rate() {
  const auto now = std::chrono::steady_clock::now();
  tokens_ =
      std::min(kFrameBurst,
               tokens_ + kFramesPerSecond * std::chrono::duration<double>(now - refill_).count());
  refill_ = now;
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

void AgentSession::on_read(beast::error_code ec, std::size_t) {
  if (ec) {
    // Beast has already answered an oversize frame with 1009 and a protocol violation with 1002.
    return finish();
  }
  if (closing_) return;
  if (!ws_.got_text()) {
    buffer_.consume(buffer_.size());
    refuse("binary_frame", "frames must be JSON text");
    return close_now(CloseCode::unsupported_data, "binary frame");
  }
  if (!within_rate()) {
    buffer_.consume(buffer_.size());
    refuse("rate_limited", "more than 200 frames per second");
    return close_now(CloseCode::rate_limited, "rate limited");
  }
  const std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  handle(text);
  if (!closing_) read();
}

void AgentSession::handle(const std::string& text) {
  aa::AgentMessage message;
  try {
    message = aa::decode_agent_message(text);
  } catch (const aa::ProtocolError& e) {
    refuse(e.code(), e.what());
    if (!hello_done_) return close_now(CloseCode::policy, "the first message must be hello");
    if (++bad_frames_ > kMaxBadFrames) {
      close_now(CloseCode::protocol_error, "too many invalid frames");
    }
    return;
  }
  if (auto* hello = std::get_if<aa::Hello>(&message)) {
    if (hello_done_) {
      refuse("hello_twice", "hello was sent already");
      return close_now(CloseCode::policy, "hello twice");
    }
    return on_hello(*hello);
  }
  if (!hello_done_) {
    refuse("hello_first", "the first message must be hello");
    return close_now(CloseCode::policy, "the first message must be hello");
  }
  const std::int64_t bench_id = bench_->id;
  if (auto* status = std::get_if<aa::Status>(&message)) {
    services_.hub.update_status(bench_id, *status);
  } else if (auto* telemetry = std::get_if<aa::Telemetry>(&message)) {
    services_.streams.publish(bench_id, *telemetry);
  } else if (auto* ack = std::get_if<aa::ControllerAck>(&message)) {
    services_.writer.post([self = shared_from_this(), a = *ack, bench_id] {
      try {
        const auto d = self->services_.repository.deployment(a.deployment_id);
        if (!d || (*d)["bench_id"].get<std::int64_t>() != bench_id) return;
        self->services_.repository.deployment_status(
            a.deployment_id, a.accepted ? "active" : "failed",
            a.accepted ? "running on the bench" : "refused by the agent: " + a.reason);
      } catch (const std::exception& e) {
        log_event(LogLevel::error, "deployment_status_not_stored",
                  {{"deployment_id", a.deployment_id}, {"error", e.what()}});
      }
    });
  } else if (auto* error = std::get_if<aa::Error>(&message)) {
    log_event(LogLevel::warn, "agent_error",
              {{"bench", bench_->name}, {"code", error->code}, {"message", error->message}});
  } else {
    on_sequenced(std::move(message));
  }
}

void AgentSession::on_hello(const aa::Hello& hello) {
  if (hello.protocol_version != aa::kProtocolVersion) {
    refuse("version_unsupported", "this server speaks protocol version 1");
    return close_now(CloseCode::version_unsupported, "protocol version");
  }
  if (hello.bench != bench_->name) {
    refuse("bench_mismatch",
           "bench: the token belongs to bench '" + bench_->name + "', not '" + hello.bench + "'");
    return close_now(CloseCode::bench_mismatch, "bench mismatch");
  }
  hello_done_ = true;
  hello_timer_.cancel();
  if (auto previous = services_.hub.attach(bench_->id, shared_from_this(), hello)) {
    previous->close_with(CloseCode::replaced, "a newer connection of this bench took over");
  }
  // The welcome's resume point is read after everything the previous session queued is stored.
  services_.writer.post([self = shared_from_this(), id = bench_->id] {
    try {
      self->services_.repository.touch(id, "online");
      const std::int64_t last = self->services_.repository.last_seq(id);
      asio::dispatch(self->ws_.get_executor(), [self, id, last] {
        self->send(aa::Welcome{id, last, 1.0});
      });
    } catch (const std::exception& e) {
      asio::dispatch(self->ws_.get_executor(), [self, what = std::string(e.what())] {
        self->close_now(CloseCode::going_away, "storage unavailable: " + what);
      });
    }
  });
}

void AgentSession::on_sequenced(aa::AgentMessage message) {
  const std::int64_t bench_id = bench_->id;
  if (const auto* f = std::get_if<aa::Fault>(&message)) services_.hub.record_fault(bench_id, *f);
  services_.writer.post([self = shared_from_this(), bench_id, message = std::move(message)] {
    std::optional<ApplyOutcome> outcome;
    std::string failure;
    try {
      outcome = self->services_.repository.apply(bench_id, message);
    } catch (const std::exception& e) {
      failure = e.what();
    }
    const std::int64_t seq = aa::sequence_number(message).value_or(0);
    asio::dispatch(self->ws_.get_executor(), [self, outcome, failure, seq] {
      if (!outcome) {
        // Not stored and not acknowledged: the agent resends it after reconnecting.
        log_event(LogLevel::error, "agent_message_not_stored",
                  {{"bench_id", self->bench_ ? self->bench_->id : std::int64_t{0}},
                   {"seq", seq},
                   {"error", failure}});
        self->refuse("storage_unavailable", "not stored; resend after reconnecting", seq);
        return self->close_now(CloseCode::going_away, "storage unavailable");
      }
      switch (outcome->kind) {
        case ApplyOutcome::Kind::applied:
          return self->send(aa::Ack{seq, false});
        case ApplyOutcome::Kind::duplicate:
          return self->send(aa::Ack{seq, true});
        case ApplyOutcome::Kind::gap:
          return self->refuse("seq_gap",
                              "seq: expected " + std::to_string(outcome->expected_seq) + ", got " +
                                  std::to_string(seq),
                              seq);
        case ApplyOutcome::Kind::rejected:
          // Consumed without storing: acknowledged so that the agent does not resend it.
          self->refuse(outcome->code, outcome->reason, seq);
          return self->send(aa::Ack{seq, false});
      }
    });
  });
}

void AgentSession::refuse(const std::string& code, const std::string& message,
                          std::optional<std::int64_t> seq) {
  send(aa::Error{code, message, seq});
}

void AgentSession::send(const aa::ServerMessage& message) {
  send_text(aa::encode(message));
}

void AgentSession::send_text(std::string text) {
  if (closing_) return;  // refuse() comes before close_now(): nothing follows the close
  writes_.push_back(std::make_shared<const std::string>(std::move(text)));
  if (!writing_) write_next();
}

void AgentSession::write_next() {
  if (writes_.empty()) {
    writing_ = false;
    if (pending_close_) {
      const auto reason = *pending_close_;
      pending_close_.reset();
      ws_.async_close(reason, [self = shared_from_this()](beast::error_code) {});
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
                      return self->finish();
                    }
                    self->write_next();
                  });
}

void AgentSession::deliver(const aa::ServerMessage& message) {
  asio::post(ws_.get_executor(), [self = shared_from_this(), text = aa::encode(message)]() mutable {
    if (!self->closing_) self->send_text(std::move(text));
  });
}

void AgentSession::close_with(CloseCode code, const std::string& reason) {
  asio::post(ws_.get_executor(), [self = shared_from_this(), code, reason] {
    if (self->closing_) return;
    self->refuse("closing", reason);
    self->close_now(code, reason);
  });
}

void AgentSession::close_now(CloseCode code, const std::string& reason) {
  if (closing_) return;
  closing_ = true;
  hello_timer_.cancel();
  finish();
  // The close frame follows the queued frames (the error message that says why).
  pending_close_ =
      websocket::close_reason(static_cast<websocket::close_code>(code), reason.substr(0, 120));
  if (!writing_) write_next();
}

void AgentSession::finish() {
  if (finished_) return;
  finished_ = true;
  // The pending hello deadline would keep the session, and its connection slot, for up to 5 s.
  hello_timer_.cancel();
  if (!bench_ || !hello_done_) return;
  services_.hub.detach(bench_->id, this);
  services_.writer.post([self = shared_from_this(), id = bench_->id] {
    try {
      if (!self->services_.hub.connected(id)) self->services_.repository.touch(id, "offline");
    } catch (const std::exception&) {
    }
  });
}

}  // namespace vvt::server
