// vvtctl stream --bench B [--experiment E] [--count N] [--duration S]: follows a bench live over
// the stream WebSocket (a single-use ticket from POST /api/v1/stream/tickets, then
// /api/v1/stream?ticket=T, both under the path prefix of --server) and prints one JSON object per
// control tick on stdout:
//   {"bench_id":B,"t":T,"r":R,"u":U,"y":Y|null}
// t on the bench's clock (s), y the held measurement (null when not a number); while an
// experiment records, also "experiment_id" and "k" (its record index, the row of the stored
// samples). With --experiment E only E's recorded ticks are printed, and the command ends when
// the record does. It also ends after N lines or S seconds, or at Ctrl-C (exit 0). Ticks the
// server dropped for a slow reader are reported on stderr.

#include <csignal>
#include <iostream>

#include "commands.hpp"
#include "online.hpp"
#include "usage.hpp"
#include "websocket_client.hpp"

namespace vvtctl {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_interrupt(int) {
  g_interrupted = 1;
}

std::int64_t positive(const std::string& text, const std::string& what) {
  if (text.empty() || text.size() > 15 || text.find_first_not_of("0123456789") != std::string::npos)
    throw UsageError(what + ": '" + text + "' is not a positive integer");
  const auto v = std::stoll(text);
  if (v < 1) throw UsageError(what + ": must be >= 1");
  return v;
}

struct Limits {
  std::optional<std::int64_t> experiment;
  std::optional<std::int64_t> count;
  std::optional<Clock::time_point> until;
};

// Prints the frame's ticks; returns false once the output is complete (count reached, or the
// followed experiment's record is over).
bool print_ticks(const json& frame, std::int64_t bench, const Limits& limits, std::int64_t& printed,
                 bool& seen_record) {
  // -1: not in an experiment (a plain integer: GCC 12 -O3 warns, falsely, that an optional read
  // in the loop below may be uninitialised).
  const std::int64_t experiment = frame.value("experiment_id", json()).is_number_integer()
                                      ? frame["experiment_id"].get<std::int64_t>()
                                      : -1;
  const bool recorded = frame.contains("first_tick") && frame["first_tick"].is_number_integer();
  if (limits.experiment) {
    if (experiment >= 0 && experiment == *limits.experiment && recorded) {
      seen_record = true;
    } else {
      return !seen_record;  // ticks after the record: it is over
    }
  }
  const double t0 = frame.at("t0_s").get<double>(), dt = frame.at("dt_s").get<double>();
  const auto& r = frame.at("r");
  const auto& u = frame.at("u");
  const auto& y = frame.at("y");
  for (std::size_t i = 0; i < r.size(); ++i) {
    json line = {{"bench_id", bench},
                 {"t", t0 + dt * static_cast<double>(i)},
                 {"r", r[i]},
                 {"u", u[i]},
                 {"y", y[i]}};
    if (experiment >= 0) line["experiment_id"] = experiment;
    if (recorded)
      line["k"] = frame["first_tick"].get<std::int64_t>() + static_cast<std::int64_t>(i);
    std::cout << line.dump() << '\n';
    if (limits.count && ++printed >= *limits.count) return false;
  }
  std::cout.flush();
  return true;
}

}  // namespace

int stream_command(Args raw) {
  const std::string usage = synopsis("stream");
  ParsedArguments args(raw, online_options({"bench", "experiment", "count", "duration"}), {});
  if (!args.positional().empty()) {
    throw UsageError("unexpected argument '" + args.positional()[0] + "'; usage: " + usage);
  }
  const auto bench_text = args.value("bench");
  if (!bench_text) throw UsageError("--bench B is required; usage: " + usage);
  const std::int64_t bench = positive(*bench_text, "--bench");
  Limits limits;
  if (auto e = args.value("experiment")) limits.experiment = positive(*e, "--experiment");
  if (auto n = args.value("count")) limits.count = positive(*n, "--count");
  if (auto d = args.number("duration")) {
    if (!(*d > 0.0)) throw UsageError("--duration must be > 0 seconds");
    limits.until = Clock::now() +
                   std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(*d));
  }

  auto http = connect(args);
  if (limits.experiment) {
    // Only a running experiment of this bench can be followed (live data is not stored here).
    auto r = http->get("/api/v1/experiments/" + std::to_string(*limits.experiment));
    if (!r.ok()) return print_response(r);
    const json e = r.json();
    if (e.value("bench_id", json()) != json(bench)) {
      std::cerr << "vvtctl stream: experiment " << *limits.experiment << " is not on bench "
                << bench << "\n";
      return 1;
    }
    if (e.value("status", "") != "running") {
      std::cerr << "vvtctl stream: experiment " << *limits.experiment << " is not running (status "
                << e.value("status", "?") << ")\n";
      return 1;
    }
  }
  auto ticket = http->post_json("/api/v1/stream/tickets", json::object());
  if (!ticket.ok()) return print_response(ticket);
  // The ticket's URL is the server's own path; behind a proxy it lives under --server's prefix
  // as the REST calls do.
  const std::string target =
      path_prefix(server_url(args)) + ticket.json().at("url").get<std::string>();
  vvt::client::WebSocketClient ws(http->host(), http->port(), target);
  ws.send_text(json{{"type", "subscribe"}, {"benches", {bench}}}.dump());

  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  std::int64_t printed = 0;
  bool seen_record = false;
  std::string text;
  while (!g_interrupted) {
    if (limits.until && Clock::now() >= *limits.until) break;
    const auto outcome = ws.receive(text, std::chrono::milliseconds(200));
    if (outcome == vvt::client::WebSocketClient::Outcome::timeout) continue;
    if (outcome == vvt::client::WebSocketClient::Outcome::closed) {
      std::cerr << "vvtctl stream: the server closed the stream (" << ws.close_code() << " "
                << ws.close_reason() << ")\n";
      return 1;
    }
    const json frame = json::parse(text, nullptr, false);
    if (!frame.is_object()) continue;
    const std::string type = frame.value("type", "");
    if (type == "error") {
      std::cerr << "vvtctl stream: " << frame.value("code", "error") << ": "
                << frame.value("message", "") << "\n";
      return 1;
    }
    if (type != "telemetry" || frame.value("bench_id", json()) != json(bench)) continue;
    if (const auto dropped = frame.value("dropped", 0); dropped > 0) {
      std::cerr << "vvtctl stream: the server dropped " << dropped
                << " ticks for this slow reader\n";
    }
    if (!print_ticks(frame, bench, limits, printed, seen_record)) break;
  }
  std::cout.flush();
  ws.close();
  return 0;
}

}  // namespace vvtctl
