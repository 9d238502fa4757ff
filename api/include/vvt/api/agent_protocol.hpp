#pragma once
// The agent <-> server WebSocket protocol (/api/v1/agents/connect), described for users in
// api/asyncapi.yaml. Text frames hold one JSON object {"type": ..., ...}; binary frames are
// refused. The messages that must not be lost (samples, fault, experiment_done) carry a sequence
// number per bench: the server applies seq only if it follows the last one it applied, acknowledges
// an older one again without applying it, and answers a gap with an error, so that resending after
// a reconnect never loses or doubles anything.

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "vvt/control/controller.hpp"
#include "vvt/sim/experiment_plan.hpp"
#include "vvt/sim/phaser_parameters.hpp"

namespace vvt::api::agent {

inline constexpr int kProtocolVersion = 1;
inline constexpr std::size_t kMaxFrameBytes = 1 << 20;
// A batch holds at most this many ticks (the agent sends every ~50 ms, i.e. ~10 at 5 ms; a
// reconnect resends batch by batch, never merged).
inline constexpr std::size_t kMaxBatchTicks = 4096;

// WebSocket close codes (RFC 6455 1000-1011, and the application range 4000-4999).
enum class CloseCode : std::uint16_t {
  normal = 1000,
  going_away = 1001,        // server or agent shutting down
  protocol_error = 1002,    // a frame that is not a valid message, after an error message
  unsupported_data = 1003,  // a binary frame
  policy = 1008,            // e.g. hello not first
  too_big = 1009,           // a frame above kMaxFrameBytes
  unauthorized = 4001,      // missing, unknown or wrong bench token
  hello_timeout = 4002,     // no hello within 5 s
  replaced = 4003,          // a newer connection of the same bench took over
  bench_mismatch = 4004,    // hello names another bench than the token's
  version_unsupported = 4005,
  rate_limited = 4008,  // more frames per second than allowed
};

// Every message type each side sends (the asyncapi.yaml test compares against these).
std::span<const std::string_view> agent_message_types();
std::span<const std::string_view> server_message_types();
// The live stream for browsers and scripts (/api/v1/stream): what a subscriber sends
// (subscribe, unsubscribe) and what the server sends (telemetry, bench_status, error).
std::span<const std::string_view> stream_client_message_types();
std::span<const std::string_view> stream_server_message_types();

// A message that cannot be accepted: `code` is a stable machine-readable reason (e.g.
// "malformed_json", "unknown_type", "invalid_field"), `what()` names the field.
class ProtocolError : public std::runtime_error {
 public:
  ProtocolError(std::string code, const std::string& message)
      : std::runtime_error(message), code_(std::move(code)) {}
  const std::string& code() const { return code_; }

 private:
  std::string code_;
};

// ---- agent -> server ----------------------------------------------------------------------
struct Hello {
  std::string bench;
  int protocol_version = kProtocolVersion;
  std::string driver;                     // "sim" | "udp" | "replay"
  std::vector<std::string> capabilities;  // e.g. "prbs_id", "step_test", "open_loop",
                                          // "set_operating_point"
  sim::OperatingPoint operating_point;
  double period_s = 0.005;
  std::int64_t last_acked_seq = 0;
};

// Samples of one experiment, in tick order: r and u at each tick from first_tick on, and the cam
// measurements (time from the start of the record, phase) that arrived during those ticks.
struct Samples {
  std::int64_t seq = 0;
  std::int64_t experiment_id = 0;
  std::int64_t first_tick = 0;
  std::vector<double> r, u;
  std::vector<double> y_time, y;
};

struct LoopStats {
  std::int64_t ticks = 0;
  std::int64_t overruns = 0;   // deadlines missed: the tick's round had not ended by the next one
  double jitter_p99_us = 0.0;  // lateness of the bench's tick start against its deadline
  double jitter_max_us = 0.0;
  double exec_mean_us = 0.0;
  double exec_max_us = 0.0;
};

struct Status {
  std::string activity = "idle";  // "idle" | "experiment"
  std::optional<std::int64_t> experiment_id;
  double progress = 0.0;                // of the running experiment, 0..1
  std::string controller = "baseline";  // "baseline" | "deployed" | "experiment" | "fallback"
  std::int64_t controller_version = 0;  // deployed version, 0 = none
  sim::OperatingPoint operating_point;
  LoopStats loop;
  std::int64_t unacked_batches = 0;
  bool realtime_priority = false;  // SCHED_FIFO and mlockall took effect
  // From an agent given several server replicas only: the one it is connected to, and how many
  // times it was welcomed by another replica than the one before.
  std::optional<std::string> server_url;
  std::optional<std::int64_t> failovers;
};

struct Fault {
  std::int64_t seq = 0;
  std::string reason;  // sim::FallbackReason as text
  std::int64_t tick = 0;
  std::optional<std::int64_t> experiment_id;
  std::int64_t controller_version = 0;
};

struct ExperimentDone {
  std::int64_t seq = 0;
  std::int64_t experiment_id = 0;
  std::string status;  // "complete" | "failed" | "stopped"
  std::string reason;
  std::int64_t tick_count = 0;
  std::int64_t measurement_count = 0;
  std::string checksum;  // SampleChecksum::hex() over every sample the agent recorded
};

// What the loop did, for live plots (not stored, not resent): every tick from t0_s (the driver's
// clock) on, dt_s apart, the reference (deg; the command for open-loop plans), the command (V) and
// the held measurement (deg). While an experiment runs, its id; from its record's first tick on,
// also the record index of the frame's first tick (the k of the stored samples). A frame never
// mixes experiments, or settling and recording.
struct Telemetry {
  double t0_s = 0.0;
  double dt_s = 0.005;
  std::vector<double> r, u, y;
  std::optional<std::int64_t> experiment_id;
  std::optional<std::int64_t> first_tick;
};

// Live frames hold contiguous ticks only; the agent and the stream fan-out both merge and trim
// them with these.
// True if `next` starts where `frame` ends (same period, within a quarter tick) and belongs to
// the same experiment phase (same experiment; record indices that follow on).
bool continues(const Telemetry& frame, const Telemetry& next);
// Appends next's ticks (an empty frame takes next's clock).
void append(Telemetry& frame, const Telemetry& next);
// Drops the oldest ticks beyond `n`; returns how many were dropped.
std::int64_t keep_last(Telemetry& frame, std::size_t n);
// The telemetry message as JSON (null for a non-finite measurement).
nlohmann::json telemetry_to_json(const Telemetry& m);

struct ControllerAck {
  std::int64_t deployment_id = 0;
  std::int64_t version = 0;
  bool accepted = false;
  std::string reason;
};

struct Error {
  std::string code;
  std::string message;
  std::optional<std::int64_t> seq;
};

// ---- server -> agent ----------------------------------------------------------------------
struct Welcome {
  std::int64_t bench_id = 0;
  std::int64_t last_seq = 0;  // the last message the server applied: resend from last_seq + 1
  double heartbeat_s = 1.0;
};

struct Ack {
  std::int64_t seq = 0;
  bool duplicate = false;  // stored before; nothing was written this time
};

struct StartExperiment {
  std::int64_t experiment_id = 0;
  sim::ExperimentPlan plan;
  std::uint64_t seed = 1;
};

struct Stop {
  std::optional<std::int64_t> experiment_id;  // none: whatever runs
};

struct DeployController {
  std::int64_t deployment_id = 0;
  std::int64_t version = 0;
  control::Controller controller;
};

struct SetOperatingPoint {
  sim::OperatingPoint operating_point;
};

using AgentMessage =
    std::variant<Hello, Samples, Status, Fault, ExperimentDone, ControllerAck, Telemetry, Error>;
using ServerMessage =
    std::variant<Welcome, Ack, StartExperiment, Stop, DeployController, SetOperatingPoint, Error>;

std::string encode(const AgentMessage& message);
std::string encode(const ServerMessage& message);
// Throw ProtocolError for malformed JSON, an unknown type, a missing or invalid field.
AgentMessage decode_agent_message(std::string_view text);
ServerMessage decode_server_message(std::string_view text);
std::string_view type_name(const AgentMessage& message);
// The seq of samples, fault and experiment_done; nullopt for the other messages.
std::optional<std::int64_t> sequence_number(const AgentMessage& message);
std::string_view type_name(const ServerMessage& message);

// Experiment plans on the wire and in REST bodies:
//   {"kind":"prbs_id", "kp", "prbs_order", "amplitude_deg", "nominal_deg", "periods", "hold",
//    "settle_s"} | {"kind":"step_test", "controller": <Controller JSON>, "steps_deg", "hold_s",
//    "settle_s"} | {"kind":"open_loop", "volts", "switch_times_s", "duration_s"}
// plus "u0" and "duration_s" (optional). Absent fields take the plan's defaults. Throws JsonError
// naming the field; the plan is also checked with sim::validate.
nlohmann::json plan_to_json(const sim::ExperimentPlan& plan);
sim::ExperimentPlan plan_from_json(const nlohmann::json& j, const std::string& field = "plan");
nlohmann::json operating_point_to_json(const sim::OperatingPoint& op);
sim::OperatingPoint operating_point_from_json(const nlohmann::json& j,
                                              const std::string& field = "operating_point");

// FNV-1a over the bits of every sample, ticks (r, u) and measurements (t, y) kept apart so that
// the batching does not change the result. Agent and server compute it the same way.
class SampleChecksum {
 public:
  void add_tick(double r, double u);
  void add_measurement(double t, double y);
  std::string hex() const;  // "ticks:measurements", 16 hex digits each

 private:
  static std::uint64_t mix(std::uint64_t h, double x);
  std::uint64_t ticks_ = 14695981039346656037ull;
  std::uint64_t measurements_ = 14695981039346656037ull;
};

}  // namespace vvt::api::agent
