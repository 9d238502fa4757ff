#include "outbox.hpp"

#include <variant>

namespace vvt::agent {

namespace aa = api::agent;

namespace {

bool reliable(const aa::AgentMessage& m) {
  return aa::sequence_number(m).has_value();
}

void set_seq(aa::AgentMessage& m, std::int64_t seq) {
  std::visit(
      [seq](auto& x) {
        if constexpr (requires { x.seq = seq; }) x.seq = seq;
      },
      m);
}

}  // namespace

void Outbox::add(aa::AgentMessage message) {
  if (!reliable(message)) {
    once_.push_back(std::move(message));
    return;
  }
  // Consecutive batches of one experiment that have not gone out yet travel as one frame: the
  // loop hands over a batch every 10 ticks, the link sends every 50 ms of wall time, and an
  // accelerated loop must not multiply the frame rate.
  // Never into a frame that went out: the server may have applied it under its seq already.
  if (auto* s = std::get_if<aa::Samples>(&message);
      s && !reliable_.empty() && !reliable_.back().sent) {
    if (auto* last = std::get_if<aa::Samples>(&reliable_.back().message);
        last && last->experiment_id == s->experiment_id &&
        last->first_tick + static_cast<std::int64_t>(last->r.size()) == s->first_tick &&
        last->r.size() + s->r.size() <= aa::kMaxBatchTicks) {
      last->r.insert(last->r.end(), s->r.begin(), s->r.end());
      last->u.insert(last->u.end(), s->u.begin(), s->u.end());
      last->y_time.insert(last->y_time.end(), s->y_time.begin(), s->y_time.end());
      last->y.insert(last->y.end(), s->y.begin(), s->y.end());
      return;
    }
  }
  const std::int64_t seq = next_seq_++;
  set_seq(message, seq);
  reliable_.push_back(Item{seq, std::move(message)});
}

void Outbox::rebase(std::int64_t last_seq) {
  // Only what went out under a seq the server has reached was applied; a message never sent (e.g.
  // recorded before the first connection) is new whatever its provisional number.
  while (!reliable_.empty() && reliable_.front().sent && reliable_.front().seq <= last_seq) {
    reliable_.pop_front();
  }
  last_acked_ = last_seq;
  std::int64_t seq = last_seq + 1;
  for (auto& item : reliable_) {
    item.seq = seq++;
    set_seq(item.message, item.seq);
  }
  next_seq_ = seq;
  sent_ = 0;
}

void Outbox::ack(std::int64_t seq) {
  while (!reliable_.empty() && reliable_.front().seq <= seq) {
    reliable_.pop_front();
    if (sent_ > 0) --sent_;
  }
  if (seq > last_acked_) last_acked_ = seq;
}

std::optional<std::string> Outbox::next_to_send(std::size_t window) {
  if (!once_.empty()) {
    std::string text = aa::encode(once_.front());
    once_.pop_front();
    return text;
  }
  if (sent_ < reliable_.size() && sent_ < window) {
    Item& item = reliable_[sent_++];
    item.sent = true;
    return aa::encode(item.message);
  }
  return std::nullopt;
}

void Outbox::link_lost() {
  sent_ = 0;
}

}  // namespace vvt::agent
