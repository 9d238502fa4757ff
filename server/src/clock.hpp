#pragma once
// Wall-clock timestamps for records: ISO 8601 UTC with milliseconds, e.g. 2026-12-12T15:04:05.123Z.

#include <cstdint>
#include <string>

namespace vvt::server {

std::string now_iso8601();
// Seconds since the Unix epoch (leases compare these across server replicas).
std::int64_t now_unix_s();

}  // namespace vvt::server
