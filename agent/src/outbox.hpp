#pragma once
// What the agent still owes the server. Reliable messages (samples, fault, experiment_done) get
// the bench's next sequence number and stay until the server acknowledges them; after a
// reconnect they are sent again from the server's resume point. Other messages (controller
// acknowledgements, errors) are sent once, when a link is up. Sample batches not sent yet merge
// (up to kMaxBatchTicks), so that the frame rate follows the link's flush interval.

#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "vvt/api/agent_protocol.hpp"

namespace vvt::agent {

class Outbox {
 public:
  void add(api::agent::AgentMessage message);
  // The server applied everything up to last_seq: drop it and resend the rest from the start.
  // Messages recorded before the first connection (or after a restart) are renumbered to follow.
  void rebase(std::int64_t last_seq);
  void ack(std::int64_t seq);
  // The next frame to send on this link, if the window of unacknowledged frames allows.
  std::optional<std::string> next_to_send(std::size_t window);
  void link_lost();  // nothing sent on the old link counts as sent

  std::size_t unacked() const { return reliable_.size(); }
  std::int64_t last_acked() const { return last_acked_; }

 private:
  struct Item {
    std::int64_t seq;
    api::agent::AgentMessage message;
    bool sent = false;  // went out on some link under this seq
  };
  std::deque<Item> reliable_;
  std::deque<api::agent::AgentMessage> once_;
  std::size_t sent_ = 0;  // reliable_ items sent on the current link
  std::int64_t next_seq_ = 1;
  std::int64_t last_acked_ = 0;
};

}  // namespace vvt::agent
