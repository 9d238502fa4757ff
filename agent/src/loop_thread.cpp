#include "loop_thread.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>

#ifdef __linux__
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#endif

namespace vvt::agent {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kHistogramBins = 10001;

// SCHED_FIFO and locked memory where permitted (a bench PC runs the agent with CAP_SYS_NICE);
// elsewhere one warning and a normal thread.
bool raise_to_realtime() {
#ifdef __linux__
  sched_param param{};
  param.sched_priority = 80;
  const bool fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
  const bool locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  if (fifo && locked) return true;
  std::fprintf(stderr,
               "vvt-agent: warning: running the control loop without %s%s%s (not permitted); "
               "jitter may be higher\n",
               fifo ? "" : "SCHED_FIFO", fifo || locked ? "" : " and ", locked ? "" : "mlockall");
  return false;
#else
  std::fprintf(stderr, "vvt-agent: warning: no real-time scheduling on this system\n");
  return false;
#endif
}

}  // namespace

LoopThread::LoopThread(BenchLoop& loop, double period_s, double speed, bool try_realtime)
    : loop_(loop),
      period_s_(period_s),
      speed_(speed),
      try_realtime_(try_realtime),
      jitter_histogram_(kHistogramBins, 0) {
  snapshot_ = loop_.status();
}

LoopThread::~LoopThread() {
  stop();
}

void LoopThread::start() {
  running_ = true;
  thread_ = std::thread([this] { run(); });
}

void LoopThread::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void LoopThread::post(Command command) {
  std::lock_guard lock(mutex_);
  commands_.push_back(std::move(command));
}

std::vector<api::agent::AgentMessage> LoopThread::take_output() {
  std::lock_guard lock(mutex_);
  std::vector<api::agent::AgentMessage> out;
  out.swap(output_);
  return out;
}

api::agent::Status LoopThread::status() {
  std::lock_guard lock(mutex_);
  api::agent::Status s = snapshot_;
  s.realtime_priority = realtime_.load();
  return s;
}

void LoopThread::exchange() {
  local_commands_.swap(commands_);
  for (auto& m : loop_.outbox()) output_.push_back(std::move(m));
  loop_.outbox().clear();
  if (ticks_since_snapshot_ >= 20) {
    ticks_since_snapshot_ = 0;
    snapshot_ = loop_.status();
    // p99 of the wake-up jitter so far.
    const std::int64_t total = stats_.ticks;
    std::int64_t seen = 0;
    std::size_t bin = 0;
    for (; bin < jitter_histogram_.size(); ++bin) {
      seen += jitter_histogram_[bin];
      if (seen * 100 >= total * 99) break;
    }
    stats_.jitter_p99_us = static_cast<double>(bin);
    stats_.exec_mean_us = total > 0 ? exec_total_us_ / static_cast<double>(total) : 0.0;
    snapshot_.loop = stats_;
  }
}

void LoopThread::run() {
  if (try_realtime_) realtime_ = raise_to_realtime();
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(period_s_ / speed_));
  auto deadline = Clock::now() + period;
  while (running_) {
    std::this_thread::sleep_until(deadline);
    const auto woke = Clock::now();
    const double jitter_us = std::chrono::duration<double, std::micro>(woke - deadline).count();
    if (mutex_.try_lock()) {
      exchange();
      mutex_.unlock();
    }
    for (auto& command : local_commands_) command(loop_);
    local_commands_.clear();
    loop_.tick();
    const double exec_us = std::chrono::duration<double, std::micro>(Clock::now() - woke).count();

    ++stats_.ticks;
    ++ticks_since_snapshot_;
    const auto bin = static_cast<std::size_t>(std::clamp(jitter_us, 0.0, 10000.0));
    ++jitter_histogram_[bin];
    stats_.jitter_max_us = std::max(stats_.jitter_max_us, jitter_us);
    stats_.exec_max_us = std::max(stats_.exec_max_us, exec_us);
    exec_total_us_ += exec_us;
    deadline += period;
    if (Clock::now() > deadline) {
      // Missed the next deadline: count it, and start again from now rather than racing to
      // catch up (a burst of late ticks would be worse for the plant than one long one).
      ++stats_.overruns;
      deadline = Clock::now() + period;
    }
  }
  // Hand over what the last ticks produced.
  std::lock_guard lock(mutex_);
  exchange();
}

}  // namespace vvt::agent
