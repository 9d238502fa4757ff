#pragma once
// Fan-out of the agents' live telemetry to the stream subscribers (/api/v1/stream). Publishing
// only appends to each subscriber's bounded buffer (at most the last kMaxTicks ticks per bench;
// older ticks are dropped and counted), so a slow subscriber never slows an agent. Contiguous
// ticks merge into one frame; a jump of the bench clock or a new experiment phase starts another.
// Also the single-use tickets browsers authenticate the stream with.

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "router.hpp"
#include "vvt/api/agent_protocol.hpp"

namespace vvt::server {

class StreamSubscriber {
 public:
  static constexpr std::size_t kMaxTicks = 6000;  // 30 s at 5 ms

  struct Pending {
    std::deque<api::agent::Telemetry> frames;  // oldest first, each of contiguous ticks
    std::int64_t dropped = 0;
    std::size_t ticks = 0;
  };

  void offer(std::int64_t bench_id, const api::agent::Telemetry& t);
  // What arrived since the last call, per bench.
  std::map<std::int64_t, Pending> take();

 private:
  std::mutex mutex_;
  std::map<std::int64_t, Pending> pending_;
};

class StreamHub {
 public:
  static constexpr std::chrono::seconds kTicketLifetime{30};

  void subscribe(const std::shared_ptr<StreamSubscriber>& s, std::int64_t bench_id);
  void unsubscribe(const StreamSubscriber* s, std::int64_t bench_id);
  void remove(const StreamSubscriber* s);
  void publish(std::int64_t bench_id, const api::agent::Telemetry& t);
  std::size_t subscriber_count() const;

  std::string issue_ticket(const Principal& principal);
  // The ticket's principal, once; nullopt if unknown, used or expired.
  std::optional<Principal> redeem_ticket(const std::string& ticket);

 private:
  mutable std::mutex mutex_;
  std::map<std::int64_t, std::map<const StreamSubscriber*, std::weak_ptr<StreamSubscriber>>>
      by_bench_;
  struct Ticket {
    Principal principal;
    std::chrono::steady_clock::time_point expires;
  };
  std::map<std::string, Ticket> tickets_;
};

}  // namespace vvt::server
