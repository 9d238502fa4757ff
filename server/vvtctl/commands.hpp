#pragma once
// The verbs of vvtctl. Each lives in its own <verb>_command.cpp. A command returns the process exit
// code; it writes its result to stdout and a single-line reason to stderr on failure.

#include <span>
#include <string_view>

namespace vvtctl {

using Args = std::span<const std::string_view>;  // arguments after the verb

int identify_command(Args args);
int design_command(Args args);
int analyze_command(Args args);
int simulate_command(Args args);
int report_command(Args args);

// Online verbs (REST calls to vvt-server; --server URL --token T), in resources_command.cpp and
// jobs_command.cpp.
int health_command(Args args);
int benches_command(Args args);
int experiments_command(Args args);
int models_command(Args args);
int families_command(Args args);
int controllers_command(Args args);
int jobs_command(Args args);
int tokens_command(Args args);
int campaign_command(Args args);  // campaign_command.cpp
// The live stream WebSocket (stream_command.cpp): one JSON line per tick.
int stream_command(Args args);

}  // namespace vvtctl
