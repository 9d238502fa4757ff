#include "thread_priority.hpp"

#include <algorithm>
#include <cerrno>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace vvt::server {

// Why nice and not SCHED_IDLE/SCHED_BATCH: on Linux a thread's nice value is per thread (its tid
// is a PRIO_PROCESS id), and nice +10 gives it about a tenth of the CPU weight of a nice-0 thread
// (110 vs 1024), so an HTTP thread that wakes up preempts a busy worker at once. SCHED_IDLE would
// also do that, but a SCHED_IDLE worker gets almost no CPU while anything else runs (other
// processes on a shared machine too): jobs could starve, and a starved worker holding the store
// mutex for a short SQL call would stall every request behind it (priority inversion). SCHED_BATCH
// keeps nice 0 and only changes wake-up preemption, which is too weak. Raising a nice value needs
// no privilege.
#ifdef __linux__
namespace {
id_t current_tid() {
  return static_cast<id_t>(syscall(SYS_gettid));
}
}  // namespace

int current_thread_nice() {
  errno = 0;
  const int nice = getpriority(PRIO_PROCESS, current_tid());
  return errno == 0 ? nice : 0;
}

int lower_current_thread_priority() {
  const int now = current_thread_nice();
  const int target = std::min(19, now + kWorkerNiceIncrement);
  if (setpriority(PRIO_PROCESS, current_tid(), target) != 0) return now;  // keep running as is
  return current_thread_nice();
}
#else
int current_thread_nice() {
  return 0;
}
int lower_current_thread_priority() {
  return 0;
}
#endif

}  // namespace vvt::server
