#include "agent_options.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>

namespace vvt::agent {

namespace {

const std::vector<std::string> kValueFlags = {
    "server",         "token", "bench",       "driver",      "rpm",          "oil-psi",
    "oil-temp",       "seed",  "u0",          "accelerated", "inject-fault", "udp-target",
    "udp-timeout-ms", "spool", "spool-after", "token-file",  "replay",       "fleet-threads"};

std::string env_name(const std::string& flag) {
  std::string name = "VVT_AGENT_";
  for (char c : flag) name += c == '-' ? '_' : static_cast<char>(std::toupper(c));
  return name;
}

double number(const std::map<std::string, std::string>& values, const std::string& flag,
              double fallback) {
  const auto it = values.find(flag);
  if (it == values.end()) return fallback;
  char* end = nullptr;
  const double x = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != '\0' || !std::isfinite(x)) {
    throw UsageError("--" + flag + " expects a number, got '" + it->second + "'");
  }
  return x;
}

}  // namespace

std::string agent_usage() {
  return "usage: vvt-agent --server ws://HOST:PORT[/PATH][,ws://...] (--token T | --token-file F)\n"
         "                 --bench NAME\n"
         "                 [--driver sim | --driver udp --udp-target HOST:PORT\n"
         "                  | --driver replay --replay FILE.csv [--replay-loop]]\n"
         "                 [--rpm 1500] [--oil-psi 60] [--oil-temp 90] [--seed 1] [--u0 2.5]\n"
         "                 [--realtime | --accelerated X] [--fleet-file FILE [--fleet-threads K]]\n"
         "                 [--spool DIR [--spool-after N]]\n"
         "  --server: the server replicas, comma-separated or the flag repeated (or both); the\n"
         "    agent connects to the first and, when the link is lost or a connect fails, moves on\n"
         "    to the next (round robin), backing off only after a full pass over the list\n"
         "  every flag may also be given as VVT_AGENT_<FLAG> (e.g. VVT_AGENT_TOKEN; a list in\n"
         "  VVT_AGENT_SERVER is comma-separated)\n";
}

AgentOptions parse_agent_options(const std::vector<std::string>& args) {
  std::map<std::string, std::string> values;
  bool realtime = false;
  for (const auto& flag : kValueFlags) {
    if (const char* v = std::getenv(env_name(flag).c_str())) values[flag] = v;
  }
  // VVT_REPLAY: the short name the replay file has on bench PCs (VVT_AGENT_REPLAY wins).
  if (const char* v = std::getenv("VVT_REPLAY"); v && !values.count("replay")) values["replay"] = v;
  if (const char* v = std::getenv("VVT_AGENT_REALTIME")) realtime = std::string(v) == "1";
  bool replay_loop = false;
  if (const char* v = std::getenv("VVT_AGENT_REPLAY_LOOP")) replay_loop = std::string(v) == "1";
  bool accelerated_flag = false;
  bool replay_on_command_line = false;
  std::vector<std::string> server_args;  // every --server on the command line
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + a + "'");
    std::string flag = a.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = flag.find('='); eq != std::string::npos) {
      inline_value = flag.substr(eq + 1);
      flag = flag.substr(0, eq);
    }
    if (flag == "realtime") {
      realtime = true;
      continue;
    }
    if (flag == "replay-loop") {
      replay_loop = replay_on_command_line = true;
      continue;
    }
    if (std::find(kValueFlags.begin(), kValueFlags.end(), flag) == kValueFlags.end()) {
      throw UsageError("unknown flag --" + flag);
    }
    if (!inline_value) {
      if (i + 1 >= args.size()) throw UsageError("--" + flag + " needs a value");
      inline_value = args[++i];
    }
    if (flag == "server") server_args.push_back(*inline_value);
    values[flag] = *inline_value;
    if (flag == "accelerated") accelerated_flag = true;
    if (flag == "replay") replay_on_command_line = true;
  }

  AgentOptions o;
  // On the command line every --server counts (in order); otherwise VVT_AGENT_SERVER's list.
  if (server_args.empty() && values.count("server")) server_args.push_back(values["server"]);
  if (server_args.empty()) throw UsageError("--server ws://HOST:PORT is required");
  try {
    o.servers = parse_server_list(server_args);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--server: ") + e.what());
  }
  if (values.count("token-file")) {
    // A secret mounted as a file keeps the token off `ps` and out of the environment.
    std::ifstream in(values["token-file"], std::ios::binary);
    if (!in) throw UsageError("--token-file: cannot read '" + values["token-file"] + "'");
    std::string token((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back())))
      token.pop_back();
    values["token"] = token;
  }
  if (!values.count("token") || values["token"].empty()) {
    throw UsageError("--token (or --token-file) is required");
  }
  o.token = values["token"];
  if (!values.count("bench") || values["bench"].empty()) throw UsageError("--bench is required");
  o.bench = values["bench"];
  if (values.count("driver")) o.driver = values["driver"];
  if (o.driver != "sim" && o.driver != "udp" && o.driver != "replay") {
    throw UsageError("--driver must be sim, udp or replay, got '" + o.driver + "'");
  }
  if (o.driver == "replay") {
    if (!values.count("replay") || values["replay"].empty()) {
      throw UsageError("--driver replay needs --replay FILE.csv");
    }
    o.replay_file = values["replay"];
    o.replay_loop = replay_loop;
  } else if (replay_on_command_line) {
    // (From the environment they are ignored: a bench PC's profile may set them for all drivers.)
    throw UsageError("--replay and --replay-loop need --driver replay");
  }
  if (values.count("udp-target")) {
    const std::string& t = values["udp-target"];
    const auto c = t.rfind(':');
    if (c == std::string::npos || c == 0) throw UsageError("--udp-target expects HOST:PORT");
    o.udp_host = t.substr(0, c);
    std::map<std::string, std::string> p{{"port", t.substr(c + 1)}};
    const double port = number(p, "port", 0);
    if (!(port >= 1 && port <= 65535 && port == std::floor(port))) {
      throw UsageError("--udp-target port must be within 1..65535");
    }
    o.udp_port = static_cast<int>(port);
  }
  if (values.count("spool")) {
    if (values["spool"].empty()) throw UsageError("--spool needs a folder");
    o.spool_dir = values["spool"];
  }
  if (values.count("spool-after")) {
    const double n = number(values, "spool-after", 0.0);
    if (!(n >= 2 && n <= 1e7 && n == std::floor(n))) {
      throw UsageError("--spool-after must be an integer within 2..10000000");
    }
    o.spool_after = static_cast<std::size_t>(n);
  }
  if (values.count("fleet-threads")) {
    const double k = number(values, "fleet-threads", 0.0);
    if (!(k >= 1 && k <= 256 && k == std::floor(k))) {
      throw UsageError("--fleet-threads must be an integer within 1..256");
    }
    o.fleet_threads = static_cast<std::size_t>(k);
  }
  if (values.count("udp-timeout-ms")) {
    o.udp_timeout_ms = number(values, "udp-timeout-ms", 0.0);
    if (!(*o.udp_timeout_ms > 0.0 && *o.udp_timeout_ms <= 1000.0)) {
      throw UsageError("--udp-timeout-ms must be within 0..1000");
    }
  }
  o.operating_point.rpm = number(values, "rpm", o.operating_point.rpm);
  o.operating_point.oil_psi = number(values, "oil-psi", o.operating_point.oil_psi);
  o.operating_point.oil_temp_c = number(values, "oil-temp", o.operating_point.oil_temp_c);
  const double seed = number(values, "seed", 1.0);
  if (!(seed >= 0.0 && seed < 9e15 && seed == std::floor(seed))) {
    throw UsageError("--seed must be a non-negative integer");
  }
  o.seed = static_cast<std::uint64_t>(seed);
  o.u0 = number(values, "u0", o.u0);
  if (realtime && accelerated_flag)
    throw UsageError("--realtime and --accelerated exclude each other");
  o.speed = realtime ? 1.0 : number(values, "accelerated", 1.0);
  if (!(o.speed >= 1.0 && o.speed <= 1000.0)) {
    throw UsageError("--accelerated must be within 1..1000");
  }
  if (values.count("inject-fault")) {
#ifdef VVT_FAULT_INJECTION
    const std::string& spec = values["inject-fault"];
    const auto at = spec.find('@');
    if (at == std::string::npos) throw UsageError("--inject-fault expects KIND@SECONDS");
    o.inject_fault = spec.substr(0, at);
    std::map<std::string, std::string> t{{"at", spec.substr(at + 1)}};
    o.inject_at_s = number(t, "at", 0.0);
    if (*o.inject_fault != "sensor_nan" && *o.inject_fault != "sensor_range" &&
        *o.inject_fault != "sensor_stale") {
      throw UsageError("--inject-fault kind must be sensor_nan, sensor_range or sensor_stale");
    }
#else
    throw UsageError("--inject-fault is only available in test builds");
#endif
  }
  return o;
}

}  // namespace vvt::agent
