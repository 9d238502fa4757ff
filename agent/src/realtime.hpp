#pragma once
// What a loop thread does to keep its deadlines: real-time scheduling where permitted, timer
// slack, absolute sleeps.

#include <chrono>

namespace vvt::agent {

// SCHED_FIFO for the calling thread and locked memory for the process where permitted (a bench
// PC runs the agent with CAP_SYS_NICE and CAP_IPC_LOCK), and malloc keeps what is freed (no
// trimming, no mmap'ed blocks); elsewhere one warning on stderr. Returns whether SCHED_FIFO and
// mlockall took effect.
bool raise_to_realtime();

// The calling thread's timer slack to the minimum (1 ns): a normal-priority loop thread otherwise
// wakes up to 50 us after its deadline. (SCHED_FIFO threads have none.)
void minimise_timer_slack();

// Sleeps until an absolute time of the steady clock (CLOCK_MONOTONIC on Linux, with
// clock_nanosleep TIMER_ABSTIME: no relative sleep computed from a now() that may be stale by the
// time the thread sleeps, as std::this_thread::sleep_until does).
void sleep_until_deadline(std::chrono::steady_clock::time_point deadline);

}  // namespace vvt::agent
