#include "bench_slot.hpp"

namespace vvt::agent {

namespace {
constexpr std::int64_t kSnapshotTicks = 20;  // 100 ms at 5 ms: the status is sent every second
}  // namespace

BenchSlot::BenchSlot(BenchLoop& loop) : loop_(loop) {
  snapshot_ = loop_.status();
}

void BenchSlot::post(Command command) {
  std::lock_guard lock(mutex_);
  commands_.push_back(std::move(command));
}

std::vector<api::agent::AgentMessage> BenchSlot::take_output() {
  std::lock_guard lock(mutex_);
  std::vector<api::agent::AgentMessage> out;
  out.swap(output_);
  return out;
}

api::agent::Status BenchSlot::status() {
  std::lock_guard lock(mutex_);
  api::agent::Status s = snapshot_;
  s.realtime_priority = realtime_.load();
  return s;
}

void BenchSlot::exchange() {
  local_commands_.swap(commands_);
  for (auto& m : loop_.outbox()) output_.push_back(std::move(m));
  loop_.outbox().clear();
  if (ticks_since_snapshot_ >= kSnapshotTicks) {
    ticks_since_snapshot_ = 0;
    snapshot_ = loop_.status();
    snapshot_.loop = stats_.summary();
  }
}

void BenchSlot::tick(Clock::time_point deadline) {
  const auto start = Clock::now();
  if (mutex_.try_lock()) {
    exchange();
    mutex_.unlock();
  }
  for (auto& command : local_commands_) command(loop_);
  local_commands_.clear();
  loop_.tick();
  const auto end = Clock::now();
  stats_.record(std::chrono::duration<double, std::micro>(start - deadline).count(),
                std::chrono::duration<double, std::micro>(end - start).count());
  ++ticks_since_snapshot_;
}

void BenchSlot::hand_over() {
  std::lock_guard lock(mutex_);
  ticks_since_snapshot_ = kSnapshotTicks;  // the final statistics too
  exchange();
}

}  // namespace vvt::agent
