#include "server_link.hpp"

#include <boost/asio/connect.hpp>
#include <cmath>
#include <iostream>

namespace vvt::agent {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace aa = api::agent;

namespace {
constexpr std::size_t kMaxLiveTicks = 400;  // per frame and flush: 2 s of loop time
}  // namespace

ServerLink::ServerLink(asio::io_context& io, LinkOptions options, BenchSlot& slot,
                       std::vector<std::string> capabilities)
    : io_(io),
      options_(std::move(options)),
      slot_(slot),
      capabilities_(std::move(capabilities)),
      resolver_(io),
      outbox_(options_.spool_dir ? Outbox(*options_.spool_dir, options_.spool_after) : Outbox()),
      flush_timer_(io),
      status_timer_(io),
      reconnect_timer_(io),
      rotation_(options_.servers.size()) {}

void ServerLink::start() {
  connect();
  on_flush_timer();
  status_timer_.expires_after(options_.status_interval);
  status_timer_.async_wait([this](beast::error_code ec) {
    if (!ec) on_status_timer();
  });
}

void ServerLink::connect() {
  ++generation_;
  open_ = welcomed_ = writing_ = false;
  write_queue_.clear();
  buffer_.clear();
  ws_ = std::make_shared<Ws>(io_);
  resolver_.async_resolve(server().host, server().port,
                          [this, g = generation_](beast::error_code ec, auto results) {
                            if (g == generation_) on_resolve(ec, results);
                          });
}

void ServerLink::on_resolve(beast::error_code ec, asio::ip::tcp::resolver::results_type results) {
  if (ec) return fail("resolve", ec);
  beast::get_lowest_layer(*ws_).expires_after(std::chrono::seconds(5));
  beast::get_lowest_layer(*ws_).async_connect(
      results, [this, g = generation_, keep = ws_](beast::error_code cec, const auto&) {
        if (g == generation_) on_connect(cec);
      });
}

void ServerLink::on_connect(beast::error_code ec) {
  if (ec) return fail("connect", ec);
  beast::get_lowest_layer(*ws_).socket().set_option(asio::ip::tcp::no_delay(true));
  beast::get_lowest_layer(*ws_).expires_never();
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout = std::chrono::seconds(5);
  timeout.idle_timeout = std::chrono::seconds(2);  // a ping after 1 s of silence, closed at 2 s
  timeout.keep_alive_pings = true;
  ws_->set_option(timeout);
  ws_->set_option(websocket::stream_base::decorator([token = options_.token](auto& req) {
    req.set(beast::http::field::authorization, "Bearer " + token);
    req.set(beast::http::field::user_agent, "vvt-agent");
  }));
  ws_->read_message_max(aa::kMaxFrameBytes);
  ws_->async_handshake(server().host + ":" + server().port, server().path,
                       [this, g = generation_, keep = ws_](beast::error_code hec) {
                         if (g == generation_) on_handshake(hec);
                       });
}

void ServerLink::on_handshake(beast::error_code ec) {
  if (ec) return fail("handshake", ec);
  open_ = true;
  ++connects_;
  ws_->text(true);
  aa::Hello hello;
  hello.bench = options_.bench;
  hello.driver = options_.driver;
  hello.capabilities = capabilities_;
  hello.operating_point = slot_.status().operating_point;
  hello.period_s = options_.period_s;
  hello.last_acked_seq = outbox_.last_acked();
  send(aa::encode(aa::AgentMessage{hello}));
  read();
}

void ServerLink::read() {
  ws_->async_read(buffer_,
                  [this, g = generation_, keep = ws_](beast::error_code ec, std::size_t n) {
                    if (g == generation_) on_read(ec, n);
                  });
}

void ServerLink::on_read(beast::error_code ec, std::size_t) {
  if (ec) return fail("read", ec);
  const std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  handle(text);
  if (open_) read();
}

void ServerLink::handle(const std::string& text) {
  aa::ServerMessage message;
  try {
    message = aa::decode_server_message(text);
  } catch (const aa::ProtocolError& e) {
    std::cerr << "vvt-agent: refused a server message (" << e.code() << "): " << e.what() << "\n";
    send(aa::encode(aa::AgentMessage{aa::Error{e.code(), e.what(), std::nullopt}}));
    return;
  }
  if (auto* w = std::get_if<aa::Welcome>(&message)) {
    // Per connection: this server's last stored seq, wherever the previous link went.
    outbox_.rebase(w->last_seq);
    welcomed_ = true;
    rotation_.welcomed();
    std::cerr << "vvt-agent: connected as bench " << w->bench_id << " to " << server().text()
              << ", resuming after seq " << w->last_seq << " (" << outbox_.unacked()
              << " to resend)\n";
    pump();
  } else if (auto* a = std::get_if<aa::Ack>(&message)) {
    outbox_.ack(a->seq);
    pump();
  } else if (auto* s = std::get_if<aa::StartExperiment>(&message)) {
    // Prepared here, so that the tick does not compute (or allocate) the plan's schedule.
    std::optional<BenchLoop::PreparedPlan> prepared;
    std::string invalid;
    try {
      prepared = BenchLoop::prepare(s->plan, options_.period_s);
    } catch (const std::exception& ex) {
      invalid = std::string("plan refused: ") + ex.what();
    }
    slot_.post([id = s->experiment_id, seed = s->seed, prepared = std::move(prepared),
                invalid](BenchLoop& loop) mutable {
      auto refused = prepared ? loop.start_experiment(id, std::move(*prepared), seed)
                              : std::optional<std::string>(invalid);
      if (refused) {
        aa::ExperimentDone done;
        done.experiment_id = id;
        done.status = "failed";
        done.reason = *refused;
        done.checksum = aa::SampleChecksum{}.hex();
        loop.outbox().emplace_back(std::move(done));
      }
    });
  } else if (auto* st = std::get_if<aa::Stop>(&message)) {
    slot_.post([id = st->experiment_id](BenchLoop& loop) { loop.stop(id); });
  } else if (auto* d = std::get_if<aa::DeployController>(&message)) {
    slot_.post([deploy = *d](BenchLoop& loop) {
      loop.deploy(deploy.deployment_id, deploy.version, deploy.controller);
    });
  } else if (auto* op = std::get_if<aa::SetOperatingPoint>(&message)) {
    slot_.post([point = op->operating_point](BenchLoop& loop) {
      if (auto refused = loop.set_operating_point(point)) {
        loop.outbox().emplace_back(aa::Error{"operating_point_refused", *refused, std::nullopt});
      }
    });
  } else if (auto* e = std::get_if<aa::Error>(&message)) {
    std::cerr << "vvt-agent: server error " << e->code << ": " << e->message << "\n";
  }
}

void ServerLink::send(std::string text) {
  write_queue_.push_back(std::make_shared<const std::string>(std::move(text)));
  if (!writing_) write_next();
}

void ServerLink::write_next() {
  if (write_queue_.empty() || !open_) {
    writing_ = false;
    return;
  }
  writing_ = true;
  auto frame = write_queue_.front();
  ws_->async_write(asio::buffer(*frame),
                   [this, g = generation_, keep = ws_, frame](beast::error_code ec, std::size_t n) {
                     if (g == generation_) on_write(ec, n);
                   });
}

void ServerLink::on_write(beast::error_code ec, std::size_t) {
  if (ec) return fail("write", ec);
  write_queue_.pop_front();
  write_next();
}

void ServerLink::fail(const std::string& what, beast::error_code ec) {
  if (stopping_) return;
  if (open_ || welcomed_) {
    std::cerr << "vvt-agent: link lost (" << what << ": " << ec.message() << "), "
              << outbox_.unacked() << " messages kept for resending\n";
  }
  const std::string from = server().text();
  const bool was_up = welcomed_;
  const auto next = rotation_.failed(was_up);
  ++generation_;  // callbacks of the old connection are ignored from now on
  open_ = welcomed_ = writing_ = false;
  write_queue_.clear();
  outbox_.link_lost();
  if (ws_) {
    beast::error_code ignored;
    beast::get_lowest_layer(*ws_).socket().close(ignored);
  }
  const auto delay = schedule_reconnect(next.delay);
  if (options_.servers.size() > 1) {
    std::cerr << "vvt-agent: " << from << " " << (was_up ? "lost" : "failed") << " (" << what
              << ": " << ec.message() << "), switching to " << server().text() << " in "
              << delay.count() << " ms\n";
  }
}

std::chrono::milliseconds ServerLink::schedule_reconnect(std::chrono::milliseconds nominal) {
  std::uniform_real_distribution<double> jitter(0.75, 1.25);
  const auto delay = std::chrono::milliseconds(
      static_cast<std::int64_t>(static_cast<double>(nominal.count()) * jitter(random_)));
  reconnect_timer_.expires_after(delay);
  reconnect_timer_.async_wait([this](beast::error_code ec) {
    if (!ec && !stopping_) connect();
  });
  return delay;
}

void ServerLink::pump() {
  std::vector<aa::Telemetry> live;
  for (auto& m : slot_.take_output()) {
    if (auto* t = std::get_if<aa::Telemetry>(&m)) {
      // One live frame per run of contiguous ticks (a restarted bench clock, or the start or end
      // of an experiment's record, starts a new one); dropped while the link is down.
      if (!live.empty() && aa::continues(live.back(), *t)) {
        aa::append(live.back(), *t);
      } else {
        live.push_back(std::move(*t));
      }
      continue;
    }
    outbox_.add(std::move(m));
  }
  if (!welcomed_) return;
  for (auto& frame : live) {
    aa::keep_last(frame, kMaxLiveTicks);
    send(aa::encode(aa::AgentMessage{std::move(frame)}));
  }
  // Keep the write queue short so that acknowledgements, not the socket buffer, pace resending.
  while (write_queue_.size() < 16) {
    auto next = outbox_.next_to_send(options_.window);
    if (!next) break;
    send(std::move(*next));
  }
}

void ServerLink::on_flush_timer() {
  pump();
  flush_timer_.expires_after(options_.flush_interval);
  flush_timer_.async_wait([this](beast::error_code ec) {
    if (!ec && !stopping_) on_flush_timer();
  });
}

void ServerLink::on_status_timer() {
  if (welcomed_) {
    aa::Status s = slot_.status();
    s.unacked_batches = static_cast<std::int64_t>(outbox_.unacked());
    // Only an agent given several replicas says which one it is on: a single-server agent's
    // status stays what servers that predate the fields accept.
    if (options_.servers.size() > 1) {
      s.server_url = server().text();
      s.failovers = rotation_.failovers();
    }
    send(aa::encode(aa::AgentMessage{s}));
  }
  status_timer_.expires_after(options_.status_interval);
  status_timer_.async_wait([this](beast::error_code ec) {
    if (!ec && !stopping_) on_status_timer();
  });
}

void ServerLink::shutdown(std::chrono::milliseconds deadline) {
  pump();
  stopping_ = true;
  flush_timer_.cancel();
  status_timer_.cancel();
  reconnect_timer_.cancel();
  if (ws_ && open_) {
    beast::get_lowest_layer(*ws_).expires_after(deadline);
    ws_->async_close(websocket::close_code::going_away, [keep = ws_](beast::error_code) {});
  }
}

}  // namespace vvt::agent
