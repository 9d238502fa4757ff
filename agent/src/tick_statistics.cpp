#include "tick_statistics.hpp"

#include <algorithm>

namespace vvt::agent {

namespace {
constexpr std::size_t kLatenessBins = 10001;  // 0..10 ms by 1 us; the last bin holds the rest
}  // namespace

TickStatistics::TickStatistics() : histogram_(kLatenessBins, 0) {}

void TickStatistics::record(double lateness_us, double exec_us) {
  ++stats_.ticks;
  const double clamped = std::clamp(lateness_us, 0.0, static_cast<double>(kLatenessBins - 1));
  ++histogram_[static_cast<std::size_t>(clamped)];
  stats_.jitter_max_us = std::max(stats_.jitter_max_us, lateness_us);
  stats_.exec_max_us = std::max(stats_.exec_max_us, exec_us);
  exec_total_us_ += exec_us;
}

api::agent::LoopStats TickStatistics::summary() const {
  api::agent::LoopStats s = stats_;
  std::int64_t seen = 0;
  std::size_t bin = 0;
  for (; bin + 1 < histogram_.size(); ++bin) {
    seen += histogram_[bin];
    if (seen * 100 >= s.ticks * 99) break;
  }
  s.jitter_p99_us = s.ticks > 0 ? static_cast<double>(bin) : 0.0;
  s.exec_mean_us = s.ticks > 0 ? exec_total_us_ / static_cast<double>(s.ticks) : 0.0;
  return s;
}

}  // namespace vvt::agent
