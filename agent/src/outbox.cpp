#include "outbox.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <variant>
#include <vector>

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

namespace {

std::filesystem::path spool_file(const std::filesystem::path& dir, std::uint64_t n) {
  char name[32];
  std::snprintf(name, sizeof name, "%020llu.json", static_cast<unsigned long long>(n));
  return dir / name;
}

}  // namespace

Outbox::Outbox(std::filesystem::path spool_dir, std::size_t memory_limit)
    : spool_dir_(std::move(spool_dir)), memory_limit_(std::max<std::size_t>(memory_limit, 2)) {
  std::filesystem::create_directories(*spool_dir_);
  // What an earlier run spooled comes first, in its order.
  std::vector<std::uint64_t> numbers;
  for (const auto& entry : std::filesystem::directory_iterator(*spool_dir_)) {
    const std::string stem = entry.path().stem().string();
    if (entry.path().extension() == ".json" && !stem.empty() &&
        stem.find_first_not_of("0123456789") == std::string::npos) {
      numbers.push_back(std::stoull(stem));
    }
  }
  std::sort(numbers.begin(), numbers.end());
  if (!numbers.empty()) {
    spool_first_ = numbers.front();
    spool_next_ = numbers.back() + 1;
    spooled_ = numbers.size();
    if (spool_next_ - spool_first_ != spooled_) {
      throw std::runtime_error("spool folder " + spool_dir_->string() + " has gaps");
    }
  }
  refill();
}

void Outbox::spill(const aa::AgentMessage& message) {
  const auto path = spool_file(*spool_dir_, spool_next_);
  const auto tmp = path.string() + ".tmp";
  {
    aa::AgentMessage numbered = message;
    set_seq(numbered, 1);  // provisional: the real seq is given when it comes back
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << aa::encode(numbered);
    if (!out.flush()) throw std::runtime_error("cannot write the spool file " + tmp);
  }
  std::filesystem::rename(tmp, path);  // whole files only
  ++spool_next_;
  ++spooled_;
}

void Outbox::refill() {
  while (spooled_ > 0 && reliable_.size() < memory_limit_ / 2 + 1) {
    const auto path = spool_file(*spool_dir_, spool_first_);
    std::ifstream in(path, std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    in.close();
    aa::AgentMessage message = aa::decode_agent_message(text);
    const std::int64_t seq = next_seq_++;
    set_seq(message, seq);
    reliable_.push_back(Item{seq, std::move(message)});
    std::filesystem::remove(path);
    ++spool_first_;
    --spooled_;
  }
}

void Outbox::add(aa::AgentMessage message) {
  if (!reliable(message)) {
    once_.push_back(std::move(message));
    return;
  }
  if (spool_dir_ && (spooled_ > 0 || reliable_.size() >= memory_limit_)) {
    return spill(message);  // behind everything in memory and in the spool, in order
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
  if (spool_dir_) refill();
}

void Outbox::ack(std::int64_t seq) {
  while (!reliable_.empty() && reliable_.front().sent && reliable_.front().seq <= seq) {
    reliable_.pop_front();
    if (sent_ > 0) --sent_;
  }
  if (seq > last_acked_) last_acked_ = seq;
  if (spool_dir_) refill();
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
