#pragma once
// What the agent still owes the server. Reliable messages (samples, fault, experiment_done) get
// the bench's next sequence number and stay until the server acknowledges them; after a
// reconnect they are sent again from the server's resume point. Other messages (controller
// acknowledgements, errors) are sent once, when a link is up. Sample batches not sent yet merge
// (up to kMaxBatchTicks), so that the frame rate follows the link's flush interval.
//
// With a spool folder, reliable messages beyond `memory_limit` go to files there (one per
// message, in order) and come back as the queue drains; files left by an earlier run of the
// agent are loaded first, so that what it had recorded but not delivered survives a restart.

#include <cstdint>
#include <deque>
#include <filesystem>
#include <optional>
#include <string>

#include "vvt/api/agent_protocol.hpp"

namespace vvt::agent {

class Outbox {
 public:
  Outbox() = default;
  // Throws std::runtime_error if the folder cannot be created or read.
  Outbox(std::filesystem::path spool_dir, std::size_t memory_limit);

  void add(api::agent::AgentMessage message);
  // The server applied everything up to last_seq: drop it and resend the rest from the start.
  // Messages recorded before the first connection (or after a restart) are renumbered to follow.
  void rebase(std::int64_t last_seq);
  void ack(std::int64_t seq);
  // The next frame to send on this link, if the window of unacknowledged frames allows.
  std::optional<std::string> next_to_send(std::size_t window);
  void link_lost();  // nothing sent on the old link counts as sent

  std::size_t unacked() const { return reliable_.size() + spooled_; }
  std::size_t spooled() const { return spooled_; }
  std::int64_t last_acked() const { return last_acked_; }

 private:
  struct Item {
    std::int64_t seq;
    api::agent::AgentMessage message;
    bool sent = false;  // went out on some link under this seq
  };
  void spill(const api::agent::AgentMessage& message);
  void refill();

  std::deque<Item> reliable_;
  std::optional<std::filesystem::path> spool_dir_;
  std::size_t memory_limit_ = 0;  // 0: no limit (no spool)
  std::size_t spooled_ = 0;
  std::uint64_t spool_first_ = 0, spool_next_ = 0;  // file numbers [first, next)
  std::deque<api::agent::AgentMessage> once_;
  std::size_t sent_ = 0;  // reliable_ items sent on the current link
  std::int64_t next_seq_ = 1;
  std::int64_t last_acked_ = 0;
};

}  // namespace vvt::agent
