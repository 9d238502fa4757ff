#pragma once
// Wall-clock timestamps for records: ISO 8601 UTC with milliseconds, e.g. 2026-12-12T15:04:05.123Z.

#include <string>

namespace vvt::server {

std::string now_iso8601();

}  // namespace vvt::server
