#pragma once
// What a running job is told from outside: cancel (a user's request, or the end of a shutdown's
// drain) and its time limit. Executors call check() between their phases, and every progress
// update is a check too; it throws JobStopped once the job must stop. Core computations that take
// a stop_requested callback (the OCC weight iteration) stop inside; others run to their end and
// the job stops at its next check.

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <string>

namespace vvt::server {

enum class StopReason { cancelled, time_limit, shutdown };

class JobStopped : public std::runtime_error {
 public:
  JobStopped(StopReason reason, const std::string& message)
      : std::runtime_error(message), reason_(reason) {}
  StopReason reason() const { return reason_; }

 private:
  StopReason reason_;
};

class JobControl {
 public:
  using Clock = std::chrono::steady_clock;

  JobControl() = default;

  // The time limit, counted from `start` (set once the job's request has been read).
  void set_time_limit(Clock::time_point start, int time_limit_s) {
    std::lock_guard lock(mutex_);
    deadline_ = start + std::chrono::seconds(time_limit_s);
    time_limit_s_ = time_limit_s;
  }

  // Thread-safe; the first reason given is kept.
  void stop(StopReason reason, const std::string& message) {
    {
      std::lock_guard lock(mutex_);
      if (stopped_) return;
      stopped_ = true;
      reason_ = reason;
      message_ = message;
    }
    wake_.notify_all();
  }

  // Throws JobStopped when stop() was called or the time limit has passed.
  void check() const {
    std::lock_guard lock(mutex_);
    throw_if_stopped_locked();
  }

  // True once check() would throw: for the stop_requested callbacks of core computations.
  bool stop_requested() const {
    std::lock_guard lock(mutex_);
    return stopped_ || Clock::now() >= deadline_;
  }

  // Sleeps up to `d`, returning early (by throwing JobStopped) when the job must stop.
  void wait_for(std::chrono::milliseconds d) const {
    std::unique_lock lock(mutex_);
    const auto until = std::min(Clock::now() + d, deadline_);
    wake_.wait_until(lock, until, [&] { return stopped_; });
    throw_if_stopped_locked();
  }

 private:
  void throw_if_stopped_locked() const {
    if (stopped_) throw JobStopped(reason_, message_);
    if (Clock::now() >= deadline_) {
      throw JobStopped(StopReason::time_limit,
                       "the job's time limit of " + std::to_string(time_limit_s_) + " s passed");
    }
  }

  Clock::time_point deadline_ = Clock::time_point::max();
  int time_limit_s_ = 0;
  mutable std::mutex mutex_;
  mutable std::condition_variable wake_;
  bool stopped_ = false;
  StopReason reason_ = StopReason::cancelled;
  std::string message_;
};

}  // namespace vvt::server
