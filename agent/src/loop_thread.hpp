#pragma once
// Runs a BenchLoop on its own thread, one tick per control period on absolute deadlines of the
// steady clock (accelerated: the period divided by the speed-up). The thread never waits on the
// network or the disk: commands and outputs pass through a mutex that it only try_locks, so a
// busy network thread delays a hand-over by a tick, never the tick. Measures the wake-up jitter,
// the overruns and the execution time of every tick.

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "bench_loop.hpp"

namespace vvt::agent {

class LoopThread {
 public:
  using Command = std::function<void(BenchLoop&)>;

  // speed: 1 = real time, > 1 = accelerated by that factor.
  LoopThread(BenchLoop& loop, double period_s, double speed, bool try_realtime);
  ~LoopThread();
  LoopThread(const LoopThread&) = delete;
  LoopThread& operator=(const LoopThread&) = delete;

  void start();
  void stop();

  // Network thread side (any thread):
  void post(Command command);
  std::vector<api::agent::AgentMessage> take_output();
  api::agent::Status status();  // snapshot, at most ~100 ms old, with the loop statistics
  bool realtime_priority() const { return realtime_.load(); }

 private:
  void run();
  void exchange();  // under the mutex (try_lock succeeded)

  BenchLoop& loop_;
  double period_s_;
  double speed_;
  bool try_realtime_;
  std::atomic<bool> running_{false};
  std::atomic<bool> realtime_{false};
  std::thread thread_;

  std::mutex mutex_;
  std::vector<Command> commands_;
  std::vector<api::agent::AgentMessage> output_;
  api::agent::Status snapshot_;

  // Loop thread only.
  std::vector<Command> local_commands_;
  std::vector<std::int64_t> jitter_histogram_;  // 1 us bins up to 10 ms
  api::agent::LoopStats stats_;
  double exec_total_us_ = 0.0;
  std::int64_t ticks_since_snapshot_ = 0;
};

}  // namespace vvt::agent
