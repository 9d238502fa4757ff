#pragma once
// What the storage reports to /metrics: its size and the upkeep of its write-ahead log.

#include <cstdint>

namespace vvt::server {

struct StorageFigures {
  std::int64_t database_bytes = 0;          // everything on disk, log included
  std::int64_t log_bytes = 0;               // the write-ahead log alone
  std::int64_t checkpoints = 0;             // passive: copy what no reader still needs
  std::int64_t restart_checkpoints = 0;     // waited for readers so that the log restarts
  std::int64_t incomplete_checkpoints = 0;  // readers held back part of the log, or a timeout
};

}  // namespace vvt::server
