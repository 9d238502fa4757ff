#include "stream_hub.hpp"

#include "auth.hpp"

namespace vvt::server {

namespace aa = api::agent;

void StreamSubscriber::offer(std::int64_t bench_id, const aa::Telemetry& t) {
  if (t.r.empty()) return;
  std::lock_guard lock(mutex_);
  Pending& p = pending_[bench_id];
  // One frame holds contiguous ticks of one experiment phase only: after a jump of the bench
  // clock (a simulated bench restarted for a seeded experiment), lost ticks or the start or end
  // of a record, the next ticks start a new frame.
  if (p.frames.empty() || !aa::continues(p.frames.back(), t)) p.frames.emplace_back();
  aa::append(p.frames.back(), t);
  p.ticks += t.r.size();
  while (p.ticks > kMaxTicks) {  // the oldest ticks go first
    aa::Telemetry& oldest = p.frames.front();
    const std::size_t excess = p.ticks - kMaxTicks;
    if (oldest.r.size() <= excess) {
      p.ticks -= oldest.r.size();
      p.dropped += static_cast<std::int64_t>(oldest.r.size());
      p.frames.pop_front();
    } else {
      p.dropped += aa::keep_last(oldest, oldest.r.size() - excess);
      p.ticks -= excess;
    }
  }
}

std::map<std::int64_t, StreamSubscriber::Pending> StreamSubscriber::take() {
  std::lock_guard lock(mutex_);
  std::map<std::int64_t, Pending> out;
  out.swap(pending_);
  return out;
}

void StreamHub::subscribe(const std::shared_ptr<StreamSubscriber>& s, std::int64_t bench_id) {
  std::lock_guard lock(mutex_);
  by_bench_[bench_id][s.get()] = s;
}

void StreamHub::unsubscribe(const StreamSubscriber* s, std::int64_t bench_id) {
  std::lock_guard lock(mutex_);
  const auto it = by_bench_.find(bench_id);
  if (it != by_bench_.end()) it->second.erase(s);
}

void StreamHub::remove(const StreamSubscriber* s) {
  std::lock_guard lock(mutex_);
  for (auto& [bench, subscribers] : by_bench_) subscribers.erase(s);
}

void StreamHub::publish(std::int64_t bench_id, const aa::Telemetry& t) {
  std::vector<std::shared_ptr<StreamSubscriber>> targets;
  {
    std::lock_guard lock(mutex_);
    const auto it = by_bench_.find(bench_id);
    if (it == by_bench_.end()) return;
    for (auto& [key, weak] : it->second) {
      if (auto s = weak.lock()) targets.push_back(std::move(s));
    }
  }
  for (auto& s : targets) s->offer(bench_id, t);
}

std::size_t StreamHub::subscriber_count() const {
  std::lock_guard lock(mutex_);
  std::set<const StreamSubscriber*> all;
  for (const auto& [bench, subscribers] : by_bench_) {
    for (const auto& [key, weak] : subscribers) all.insert(key);
  }
  return all.size();
}

std::string StreamHub::issue_ticket(const Principal& principal) {
  const std::string ticket = generate_token_secret();
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  for (auto it = tickets_.begin(); it != tickets_.end();) {
    it = it->second.expires < now ? tickets_.erase(it) : std::next(it);
  }
  tickets_[ticket] = Ticket{principal, now + kTicketLifetime};
  return ticket;
}

std::optional<Principal> StreamHub::redeem_ticket(const std::string& ticket) {
  std::lock_guard lock(mutex_);
  const auto it = tickets_.find(ticket);
  if (it == tickets_.end()) return std::nullopt;
  const Ticket t = it->second;
  tickets_.erase(it);
  if (t.expires < std::chrono::steady_clock::now()) return std::nullopt;
  return t.principal;
}

}  // namespace vvt::server
