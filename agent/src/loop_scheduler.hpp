#pragma once
// One loop thread that ticks its benches (one or many BenchSlots) once per control period on
// absolute deadlines of the steady clock (accelerated: the period divided by the speed-up), in a
// fixed order. A single bench gets a scheduler of its own, real-time where permitted; a fleet
// shares a few (one per core) rather than running a thread per bench, which on a small machine
// spends the cores on wake-ups. If a round ends after the next deadline, every bench in it missed
// that deadline: each counts an overrun, and the round starts again from now rather than racing
// to catch up (a burst of late ticks would be worse for the plant than one long one).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "bench_slot.hpp"

namespace vvt::agent {

class LoopScheduler {
 public:
  using Clock = BenchSlot::Clock;

  // speed: 1 = real time, > 1 = accelerated by that factor. The slots outlive the scheduler.
  LoopScheduler(std::vector<BenchSlot*> slots, double period_s, double speed, bool try_realtime);
  ~LoopScheduler();
  LoopScheduler(const LoopScheduler&) = delete;
  LoopScheduler& operator=(const LoopScheduler&) = delete;

  void start();
  // Joins the thread after the round under way, then hands every slot's output over.
  void stop();

  std::int64_t rounds() const { return rounds_.load(); }

 private:
  void run();

  std::vector<BenchSlot*> slots_;
  Clock::duration period_;
  bool try_realtime_;
  std::atomic<bool> running_{false};
  std::atomic<std::int64_t> rounds_{0};
  std::thread thread_;
};

// Spreads n benches over at most `threads` schedulers, bench i on scheduler i % threads: the
// slot indices of each scheduler.
std::vector<std::vector<std::size_t>> spread_benches(std::size_t n, std::size_t threads);

}  // namespace vvt::agent
