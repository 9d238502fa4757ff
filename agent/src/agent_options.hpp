#pragma once
// vvt-agent's command line. Every flag may also come from the environment as VVT_AGENT_<FLAG>
// (upper case, dashes as underscores, e.g. VVT_AGENT_SERVER); a flag on the command line wins.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "server_url.hpp"
#include "vvt/sim/phaser_parameters.hpp"

namespace vvt::agent {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct AgentOptions {
  // --server ws://HOST:PORT[/PATH][,...] (or repeated): the replicas, tried in this order.
  std::vector<ServerUrl> servers;
  std::string token;
  std::string bench;
  std::string driver = "sim";          // sim | udp | replay
  std::string udp_host = "127.0.0.1";  // --udp-target HOST:PORT (the bench's I/O target)
  int udp_port = 9750;
  std::optional<double> udp_timeout_ms;  // wait for the target's answer; default 80 % of a period
  std::string replay_file;  // --replay FILE.csv (also VVT_REPLAY): the recording of --driver replay
  bool replay_loop = false;              // --replay-loop: start the file again at its end
  std::optional<std::string> spool_dir;  // --spool DIR: unacknowledged messages beyond memory
  std::size_t spool_after = 20000;       // --spool-after N messages in memory (~17 min of data)
  sim::OperatingPoint operating_point;
  std::uint64_t seed = 1;
  double u0 = 2.5;
  double speed = 1.0;  // --realtime: 1; --accelerated X: X
  double period_s = 0.005;
  // --fleet-threads K: the loop threads that tick a --fleet-file's benches (default: one per
  // core). A single bench always has a loop thread of its own.
  std::optional<std::size_t> fleet_threads;
  // --inject-fault KIND@S (builds with VVT_FAULT_INJECTION only): sensor_nan, sensor_range or
  // sensor_stale from simulated time S on.
  std::optional<std::string> inject_fault;
  double inject_at_s = 0.0;
};

// Throws UsageError naming the flag.
AgentOptions parse_agent_options(const std::vector<std::string>& args);
std::string agent_usage();

}  // namespace vvt::agent
