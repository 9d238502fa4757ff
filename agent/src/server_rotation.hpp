#pragma once
// Which of the --server replicas the link tries next, and how long it waits first (nominal, before
// the link's jitter). Round robin: a lost link or a failed attempt moves on to the next replica at
// once, so that a dead one costs at most its connect timeout; only a full pass over the list that
// reached no server backs off (0.2 s doubling to 5 s), and a welcome resets the backoff. After a
// lost link the agent still waits the first backoff (jittered), so that the agents of a dead
// replica do not all reach the next one in the same instant. With one replica this is the plain
// exponential backoff of a single server.
//
// No clock and no I/O: the link asks it at each failure, the unit tests drive it directly.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace vvt::agent {

class ServerRotation {
 public:
  static constexpr std::chrono::milliseconds kFirstBackoff{200};
  static constexpr std::chrono::milliseconds kMaxBackoff{5000};

  explicit ServerRotation(std::size_t servers);

  std::size_t current() const { return current_; }
  // Welcomes by another replica than the one that welcomed the agent before.
  std::int64_t failovers() const { return failovers_; }

  // The current replica welcomed the agent: the next pass starts from it, the backoff from 0.2 s.
  void welcomed();

  struct Next {
    std::size_t server;
    std::chrono::milliseconds delay;
  };
  // The attempt on the current replica failed, or (link_was_up) its welcomed link was lost.
  Next failed(bool link_was_up);

 private:
  std::size_t servers_;
  std::size_t current_ = 0;
  std::size_t failed_in_pass_ = 0;  // replicas that failed since the pass began
  std::chrono::milliseconds backoff_ = kFirstBackoff;
  std::optional<std::size_t> last_welcomed_;
  std::int64_t failovers_ = 0;
};

}  // namespace vvt::agent
