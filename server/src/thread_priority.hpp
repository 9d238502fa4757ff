#pragma once
// Job workers run numerics for seconds; the HTTP threads answer in microseconds. On a 2-core
// machine both compete for the CPU, so the workers run at a lower scheduling priority.

namespace vvt::server {

// How much nicer than the process the job workers are (Linux nice levels, 0..19).
inline constexpr int kWorkerNiceIncrement = 10;

// Makes the calling thread kWorkerNiceIncrement nicer than it is now (capped at 19). Returns the
// thread's new nice value, or the unchanged one where per-thread priorities are not available.
int lower_current_thread_priority();

// The calling thread's nice value (0 on systems without per-thread priorities).
int current_thread_nice();

}  // namespace vvt::server
