#pragma once
// Real-time scheduling for the calling thread: SCHED_FIFO and locked memory where permitted (a
// bench PC runs the agent with CAP_SYS_NICE and CAP_IPC_LOCK); elsewhere one warning on stderr
// and nothing changes.

namespace vvt::agent {

// Returns whether both took effect.
bool raise_to_realtime();

}  // namespace vvt::agent
