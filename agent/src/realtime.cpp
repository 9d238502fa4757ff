#include "realtime.hpp"

#include <cstdio>

#ifdef __linux__
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#endif

namespace vvt::agent {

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

}  // namespace vvt::agent
