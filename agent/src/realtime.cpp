#include "realtime.hpp"

#include <cerrno>
#include <cstdio>
#include <thread>

#ifdef __linux__
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>
#endif

namespace vvt::agent {

bool raise_to_realtime() {
#ifdef __linux__
  sched_param param{};
  param.sched_priority = 80;
  const bool fifo = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
  // Freed memory stays in the (locked) heap, and large blocks (an experiment's schedule) come
  // from it too: otherwise the loop thread's free of a megabyte is a munmap (and the next start
  // an mmap populated page by page under the process's memory lock), 0.3-2 ms inside a tick.
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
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

void minimise_timer_slack() {
#ifdef __linux__
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
#endif
}

void sleep_until_deadline(std::chrono::steady_clock::time_point deadline) {
#ifdef __linux__
  // libstdc++'s steady_clock is CLOCK_MONOTONIC.
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(deadline.time_since_epoch()).count();
  timespec at{};
  at.tv_sec = static_cast<time_t>(ns / 1000000000);
  at.tv_nsec = static_cast<long>(ns % 1000000000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
  }
#else
  std::this_thread::sleep_until(deadline);
#endif
}

}  // namespace vvt::agent
