#pragma once
// Where one bench's control loop meets the network: the commands the link posts, the messages the
// loop produced, a status snapshot and the bench's tick statistics. A LoopScheduler ticks it on
// its deadlines (alone on a real-time thread, or with many others on a fleet thread); ServerLink
// talks to it and does not know which.
//
// The scheduler side never waits on the network: it only try_locks the mutex, so a busy network
// thread delays a hand-over by a tick, never the tick.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <vector>

#include "bench_loop.hpp"
#include "tick_statistics.hpp"

namespace vvt::agent {

class BenchSlot {
 public:
  using Clock = std::chrono::steady_clock;
  using Command = std::function<void(BenchLoop&)>;

  explicit BenchSlot(BenchLoop& loop);
  BenchSlot(const BenchSlot&) = delete;
  BenchSlot& operator=(const BenchSlot&) = delete;

  // ---- network side (any thread) ----
  void post(Command command);
  std::vector<api::agent::AgentMessage> take_output();
  api::agent::Status status();  // snapshot, at most ~20 ticks old, with the loop statistics
  bool realtime_priority() const { return realtime_.load(); }

  // ---- scheduler side (one thread at a time) ----
  // Ticks the bench once for `deadline`: lateness is measured from now, when this bench's turn
  // comes (after the benches ticked before it in the round), not from the thread's wake-up.
  void tick(Clock::time_point deadline);
  // The bench missed a deadline (its round did not end before the next one).
  void count_overrun() { stats_.count_overrun(); }
  void set_realtime(bool on) { realtime_ = on; }
  // After the last tick: hands over what is left, waiting for the mutex.
  void hand_over();

 private:
  void exchange();  // under the mutex

  BenchLoop& loop_;
  std::atomic<bool> realtime_{false};

  std::mutex mutex_;
  std::vector<Command> commands_;
  std::vector<api::agent::AgentMessage> output_;
  api::agent::Status snapshot_;

  // Scheduler side only.
  std::vector<Command> local_commands_;
  TickStatistics stats_;
  std::int64_t ticks_since_snapshot_ = 0;
};

}  // namespace vvt::agent
