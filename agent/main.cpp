// vvt-agent: runs a bench's 5 ms control loop and connects it to vvt-server (see README). A
// single bench has a loop thread of its own (real-time where permitted). With --fleet-file it runs
// many simulated benches in one process, the load generator of the streaming benchmark: one link
// per bench, one network thread for all, and the benches spread over --fleet-threads loop threads
// (default one per core), each ticking its share on the shared deadlines.
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>

#include "agent_options.hpp"
#include "bench_loop.hpp"
#include "fault_injecting_driver.hpp"
#include "loop_scheduler.hpp"
#include "replay_driver.hpp"
#include "server_link.hpp"
#include "sim_driver.hpp"
#include "udp_driver.hpp"

namespace {

using namespace vvt::agent;

struct RunningBench {
  std::unique_ptr<Driver> driver;
  std::unique_ptr<BenchLoop> loop;
  std::unique_ptr<BenchSlot> slot;
  std::unique_ptr<ServerLink> link;
};

std::unique_ptr<Driver> make_bench_driver(const AgentOptions& options) {
  if (options.driver == "replay") {
    return std::make_unique<ReplayDriver>(options.replay_file, options.operating_point,
                                          options.period_s, options.replay_loop);
  }
  if (options.driver == "udp") {
    // Wait for the target's answer at most 80 % of the (accelerated) period.
    const auto timeout = std::chrono::microseconds(
        static_cast<long>(options.udp_timeout_ms ? 1e3 * *options.udp_timeout_ms
                                                 : 0.8e6 * options.period_s / options.speed));
    return std::make_unique<UdpDriver>(options.udp_host, options.udp_port, options.operating_point,
                                       timeout);
  }
  return std::make_unique<SimDriver>(options.operating_point, options.seed, options.period_s);
}

// The bench's driver, behind the test builds' --inject-fault where it is given (any driver).
std::unique_ptr<Driver> make_driver(const AgentOptions& options) {
  auto driver = make_bench_driver(options);
  if (!options.inject_fault) return driver;
  const bool silent = *options.inject_fault == "sensor_stale";
  const double value =
      *options.inject_fault == "sensor_nan" ? std::numeric_limits<double>::quiet_NaN() : 90.0;
  return std::make_unique<FaultInjectingDriver>(std::move(driver), options.inject_at_s, value,
                                                silent);
}

RunningBench make_bench(boost::asio::io_context& io, const AgentOptions& options) {
  RunningBench b;
  b.driver = make_driver(options);
  BenchLoopOptions loop_options;
  loop_options.period_s = options.period_s;
  loop_options.u0 = options.u0;
  b.loop = std::make_unique<BenchLoop>(*b.driver, loop_options);
  b.slot = std::make_unique<BenchSlot>(*b.loop);
  LinkOptions link_options;
  link_options.servers = options.servers;
  link_options.token = options.token;
  link_options.bench = options.bench;
  link_options.driver = options.driver;
  link_options.period_s = options.period_s;
  if (options.spool_dir) {
    // One folder per bench of a fleet.
    link_options.spool_dir = *options.spool_dir + "/" + options.bench;
    link_options.spool_after = options.spool_after;
  }
  std::vector<std::string> capabilities = {"prbs_id", "step_test", "open_loop"};
  if (b.driver->can_set_operating_point()) capabilities.emplace_back("set_operating_point");
  b.link = std::make_unique<ServerLink>(io, link_options, *b.slot, std::move(capabilities));
  return b;
}

// Lines "NAME TOKEN [RPM OIL_PSI]" (# comments allowed).
std::vector<AgentOptions> fleet_from(const AgentOptions& base, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("cannot read --fleet-file " + path);
  std::vector<AgentOptions> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    AgentOptions o = base;
    if (!(fields >> o.bench >> o.token)) throw UsageError("--fleet-file: bad line '" + line + "'");
    double rpm = 0, oil = 0;
    if (fields >> rpm >> oil) {
      o.operating_point.rpm = rpm;
      o.operating_point.oil_psi = oil;
    }
    o.seed = base.seed + out.size();
    out.push_back(std::move(o));
  }
  if (out.empty()) throw UsageError("--fleet-file " + path + " lists no bench");
  return out;
}

std::string server_list(const std::vector<ServerUrl>& servers) {
  std::string out;
  for (const auto& s : servers) {
    if (!out.empty()) out += ", then ";
    out += s.text();
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  AgentOptions options;
  std::vector<AgentOptions> benches;
  std::string fleet_file;
  try {
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() == 1 && (args[0] == "--help" || args[0] == "-h")) {
      std::cout << agent_usage();
      return 0;
    }
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] == "--fleet-file") {
        fleet_file = args[i + 1];
        args.erase(args.begin() + static_cast<std::ptrdiff_t>(i),
                   args.begin() + static_cast<std::ptrdiff_t>(i) + 2);
        // Token and bench come from the file.
        args.insert(args.end(), {"--token", "fleet", "--bench", "fleet"});
        break;
      }
    }
    options = parse_agent_options(args);
    benches =
        fleet_file.empty() ? std::vector<AgentOptions>{options} : fleet_from(options, fleet_file);
  } catch (const UsageError& e) {
    std::cerr << "vvt-agent: " << e.what() << "\n" << agent_usage();
    return 2;
  }
  try {
    boost::asio::io_context io;
    std::vector<RunningBench> running;
    running.reserve(benches.size());
    for (const auto& o : benches) running.push_back(make_bench(io, o));
    // Real-time priority for a single bench in real time only: a fleet is a load generator, and
    // fleet threads at SCHED_FIFO would starve the server they load.
    const bool single = fleet_file.empty();
    const bool try_realtime = single && options.speed == 1.0;
    const std::size_t threads =
        single ? 1
               : options.fleet_threads.value_or(std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::unique_ptr<LoopScheduler>> schedulers;
    for (const auto& share : spread_benches(running.size(), threads)) {
      std::vector<BenchSlot*> slots;
      for (const std::size_t i : share) slots.push_back(running[i].slot.get());
      schedulers.push_back(std::make_unique<LoopScheduler>(std::move(slots), options.period_s,
                                                           options.speed, try_realtime));
    }

    boost::asio::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](const boost::system::error_code&, int) {
      for (auto& b : running) b.link->shutdown(std::chrono::milliseconds(500));
      io.stop();
    });
    for (auto& s : schedulers) s->start();
    for (auto& b : running) b.link->start();
    std::cerr << "vvt-agent: " << running.size() << " bench(es), first '" << benches[0].bench
              << "' (" << options.driver << ", " << running[0].driver->operating_point().rpm
              << " rpm, x" << options.speed << ") on " << schedulers.size() << " loop thread(s) -> "
              << server_list(options.servers) << "\n";
    io.run();
    for (auto& s : schedulers) s->stop();
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "vvt-agent: " << e.what() << "\n";
    return 1;
  }
}
