#include "loop_scheduler.hpp"

#include <algorithm>

#include "realtime.hpp"
#include "vvt/error.hpp"

namespace vvt::agent {

LoopScheduler::LoopScheduler(std::vector<BenchSlot*> slots, double period_s, double speed,
                             bool try_realtime)
    : slots_(std::move(slots)),
      period_(std::chrono::duration_cast<Clock::duration>(
          std::chrono::duration<double>(period_s / speed))),
      try_realtime_(try_realtime) {
  if (slots_.empty()) throw InvalidArgument("loop scheduler: no bench to tick");
  if (!(period_ > Clock::duration::zero())) throw InvalidArgument("loop scheduler: period > 0");
}

LoopScheduler::~LoopScheduler() {
  stop();
}

void LoopScheduler::start() {
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void LoopScheduler::stop() {
  running_ = false;
  if (!thread_.joinable()) return;
  thread_.join();
  for (auto* slot : slots_) slot->hand_over();
}

void LoopScheduler::run() {
  minimise_timer_slack();
  if (try_realtime_) {
    const bool realtime = raise_to_realtime();
    for (auto* slot : slots_) slot->set_realtime(realtime);
  }
  auto deadline = Clock::now() + period_;
  while (running_) {
    sleep_until_deadline(deadline);
    for (auto* slot : slots_) slot->tick(deadline);
    ++rounds_;
    deadline += period_;
    const auto now = Clock::now();
    if (now > deadline) {
      for (auto* slot : slots_) slot->count_overrun();
      deadline = now + period_;
    }
  }
}

std::vector<std::vector<std::size_t>> spread_benches(std::size_t n, std::size_t threads) {
  const std::size_t k = std::clamp<std::size_t>(threads, 1, std::max<std::size_t>(n, 1));
  std::vector<std::vector<std::size_t>> out(n == 0 ? 0 : k);
  for (std::size_t i = 0; i < n; ++i) out[i % k].push_back(i);
  return out;
}

}  // namespace vvt::agent
