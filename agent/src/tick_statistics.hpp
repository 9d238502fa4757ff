#pragma once
// One bench's loop statistics: the lateness of each tick's start against its deadline (1 us bins
// up to 10 ms, so the p99 needs no sorting), the ticks that missed the next deadline, and the
// execution time of the bench's own tick. Plain data of one thread, no locking, no allocation
// after construction.

#include <cstdint>
#include <vector>

#include "vvt/api/agent_protocol.hpp"

namespace vvt::agent {

class TickStatistics {
 public:
  TickStatistics();

  void record(double lateness_us, double exec_us);
  void count_overrun() { ++stats_.overruns; }

  // Ticks, overruns, lateness p99 and max, execution mean and max.
  api::agent::LoopStats summary() const;

 private:
  std::vector<std::int64_t> histogram_;
  api::agent::LoopStats stats_;
  double exec_total_us_ = 0.0;
};

}  // namespace vvt::agent
