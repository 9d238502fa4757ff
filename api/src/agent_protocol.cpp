#include "vvt/api/agent_protocol.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "vvt/api/controller_json.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/prbs.hpp"

namespace vvt::api::agent {

using nlohmann::json;

namespace {

// In the order of the AgentMessage and ServerMessage alternatives.
constexpr std::array<std::string_view, 8> kAgentTypes = {
    "hello",           "samples",        "status",    "fault",
    "experiment_done", "controller_ack", "telemetry", "error"};
constexpr std::array<std::string_view, 2> kStreamClientTypes = {"subscribe", "unsubscribe"};
constexpr std::array<std::string_view, 3> kStreamServerTypes = {"telemetry", "bench_status",
                                                                "error"};
constexpr std::array<std::string_view, 7> kServerTypes = {
    "welcome", "ack", "start_experiment", "stop", "deploy_controller", "set_operating_point",
    "error"};

[[noreturn]] void invalid(const std::string& field, const std::string& what) {
  throw ProtocolError("invalid_field", field + ": " + what);
}

// Field readers over one JSON object; every error names the field. Unknown keys are refused, so
// that a misspelt field is an error rather than a silent default.
class Fields {
 public:
  Fields(const json& j, std::string path) : j_(j), path_(std::move(path)) {
    if (!j_.is_object()) invalid(path_.empty() ? "message" : path_, "expected an object");
  }
  std::string field(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  const json* find(std::string_view key) {
    seen_.emplace_back(key);
    const auto it = j_.find(key);
    if (it == j_.end() || it->is_null()) return nullptr;
    return &*it;
  }
  const json& required(std::string_view key) {
    const json* v = find(key);
    if (!v) invalid(field(key), "missing");
    return *v;
  }
  double number(std::string_view key) { return as_number(required(key), field(key)); }
  std::optional<double> optional_number(std::string_view key) {
    const json* v = find(key);
    if (!v) return std::nullopt;
    return as_number(*v, field(key));
  }
  std::int64_t integer(std::string_view key, std::int64_t min = 0) {
    return as_integer(required(key), field(key), min);
  }
  std::optional<std::int64_t> optional_integer(std::string_view key, std::int64_t min = 0) {
    const json* v = find(key);
    if (!v) return std::nullopt;
    return as_integer(*v, field(key), min);
  }
  std::string string(std::string_view key, std::size_t max_length = 200) {
    const json& v = required(key);
    return as_string(v, field(key), max_length);
  }
  std::string optional_string(std::string_view key, std::string fallback = {},
                              std::size_t max_length = 1000) {
    const json* v = find(key);
    if (!v) return fallback;
    return as_string(*v, field(key), max_length);
  }
  bool optional_bool(std::string_view key, bool fallback) {
    const json* v = find(key);
    if (!v) return fallback;
    if (!v->is_boolean()) invalid(field(key), "expected true or false");
    return v->get<bool>();
  }
  std::vector<double> numbers(std::string_view key, std::size_t max_count) {
    const json& v = required(key);
    return as_numbers(v, field(key), max_count);
  }
  // Refuses keys that were never asked for.
  void done() const {
    for (const auto& [key, value] : j_.items()) {
      bool known = key == "type";
      for (const auto& s : seen_) known = known || s == key;
      if (!known) invalid(field(key), "unknown field");
    }
  }

  static double as_number(const json& v, const std::string& field) {
    if (!v.is_number()) invalid(field, "expected a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) invalid(field, "expected a finite number");
    return x;
  }
  static std::int64_t as_integer(const json& v, const std::string& field, std::int64_t min) {
    if (!v.is_number_integer()) invalid(field, "expected an integer");
    if (v.is_number_unsigned() &&
        v.get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      invalid(field, "too large");
    }
    const auto x = v.get<std::int64_t>();
    if (x < min) invalid(field, "must be >= " + std::to_string(min));
    return x;
  }
  static std::string as_string(const json& v, const std::string& field, std::size_t max_length) {
    if (!v.is_string()) invalid(field, "expected a string");
    std::string s = v.get<std::string>();
    if (s.size() > max_length) invalid(field, "longer than " + std::to_string(max_length));
    return s;
  }
  static std::vector<double> as_numbers(const json& v, const std::string& field,
                                        std::size_t max_count) {
    if (!v.is_array()) invalid(field, "expected an array of numbers");
    if (v.size() > max_count) invalid(field, "more than " + std::to_string(max_count) + " values");
    std::vector<double> out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      out.push_back(as_number(v[i], field + "[" + std::to_string(i) + "]"));
    }
    return out;
  }

 private:
  const json& j_;
  std::string path_;
  std::vector<std::string> seen_;
};

json stats_to_json(const LoopStats& s) {
  return {{"ticks", s.ticks},
          {"overruns", s.overruns},
          {"jitter_p99_us", s.jitter_p99_us},
          {"jitter_max_us", s.jitter_max_us},
          {"exec_mean_us", s.exec_mean_us},
          {"exec_max_us", s.exec_max_us}};
}

LoopStats stats_from_json(const json& j, const std::string& path) {
  Fields in(j, path);
  LoopStats s;
  s.ticks = in.integer("ticks");
  s.overruns = in.integer("overruns");
  s.jitter_p99_us = in.number("jitter_p99_us");
  s.jitter_max_us = in.number("jitter_max_us");
  s.exec_mean_us = in.number("exec_mean_us");
  s.exec_max_us = in.number("exec_max_us");
  in.done();
  return s;
}

json optional_id(const std::optional<std::int64_t>& id) {
  return id ? json(*id) : json(nullptr);
}

// Wraps a JsonError or InvalidArgument from the shared readers (plans, controllers) as a
// ProtocolError with the same message.
template <class F>
auto translated(F&& f) {
  try {
    return f();
  } catch (const JsonError& e) {
    throw ProtocolError("invalid_field", e.what());
  } catch (const InvalidArgument& e) {
    throw ProtocolError("invalid_field", e.what());
  }
}

json to_json(const Hello& m) {
  return {{"type", "hello"},
          {"bench", m.bench},
          {"protocol_version", m.protocol_version},
          {"driver", m.driver},
          {"capabilities", m.capabilities},
          {"operating_point", operating_point_to_json(m.operating_point)},
          {"period_s", m.period_s},
          {"last_acked_seq", m.last_acked_seq}};
}
json to_json(const Samples& m) {
  return {{"type", "samples"},          {"seq", m.seq}, {"experiment_id", m.experiment_id},
          {"first_tick", m.first_tick}, {"r", m.r},     {"u", m.u},
          {"y_time", m.y_time},         {"y", m.y}};
}
json to_json(const Status& m) {
  json j = {{"type", "status"},
            {"activity", m.activity},
            {"experiment_id", optional_id(m.experiment_id)},
            {"progress", m.progress},
            {"controller", m.controller},
            {"controller_version", m.controller_version},
            {"operating_point", operating_point_to_json(m.operating_point)},
            {"loop", stats_to_json(m.loop)},
            {"unacked_batches", m.unacked_batches},
            {"realtime_priority", m.realtime_priority}};
  if (m.server_url) j["server_url"] = *m.server_url;
  if (m.failovers) j["failovers"] = *m.failovers;
  return j;
}
json to_json(const Fault& m) {
  return {{"type", "fault"},
          {"seq", m.seq},
          {"reason", m.reason},
          {"tick", m.tick},
          {"experiment_id", optional_id(m.experiment_id)},
          {"controller_version", m.controller_version}};
}
json to_json(const ExperimentDone& m) {
  return {{"type", "experiment_done"},
          {"seq", m.seq},
          {"experiment_id", m.experiment_id},
          {"status", m.status},
          {"reason", m.reason},
          {"tick_count", m.tick_count},
          {"measurement_count", m.measurement_count},
          {"checksum", m.checksum}};
}
json to_json(const ControllerAck& m) {
  return {{"type", "controller_ack"},
          {"deployment_id", m.deployment_id},
          {"version", m.version},
          {"accepted", m.accepted},
          {"reason", m.reason}};
}
json to_json(const Telemetry& m) {
  return telemetry_to_json(m);
}
json to_json(const Error& m) {
  json j = {{"type", "error"}, {"code", m.code}, {"message", m.message}};
  if (m.seq) j["seq"] = *m.seq;
  return j;
}
json to_json(const Welcome& m) {
  return {{"type", "welcome"},
          {"bench_id", m.bench_id},
          {"last_seq", m.last_seq},
          {"heartbeat_s", m.heartbeat_s}};
}
json to_json(const Ack& m) {
  return {{"type", "ack"}, {"seq", m.seq}, {"duplicate", m.duplicate}};
}
json to_json(const StartExperiment& m) {
  return {{"type", "start_experiment"},
          {"experiment_id", m.experiment_id},
          {"plan", plan_to_json(m.plan)},
          {"seed", m.seed}};
}
json to_json(const Stop& m) {
  return {{"type", "stop"}, {"experiment_id", optional_id(m.experiment_id)}};
}
json to_json(const DeployController& m) {
  return {{"type", "deploy_controller"},
          {"deployment_id", m.deployment_id},
          {"version", m.version},
          {"controller", controller_to_json(m.controller)}};
}
json to_json(const SetOperatingPoint& m) {
  return {{"type", "set_operating_point"},
          {"operating_point", operating_point_to_json(m.operating_point)}};
}

json parse_object(std::string_view text, std::string& type) {
  if (text.size() > kMaxFrameBytes) throw ProtocolError("too_big", "frame larger than 1 MiB");
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw ProtocolError("malformed_json", "the frame is not valid JSON");
  if (!j.is_object()) throw ProtocolError("malformed_json", "the frame is not a JSON object");
  const auto it = j.find("type");
  if (it == j.end() || !it->is_string()) {
    throw ProtocolError("invalid_field", "type: missing or not a string");
  }
  type = it->get<std::string>();
  return j;
}

Error error_from(Fields& in) {
  Error m;
  m.code = in.string("code", 100);
  m.message = in.optional_string("message", "", 2000);
  m.seq = in.optional_integer("seq");
  return m;
}

}  // namespace

std::span<const std::string_view> agent_message_types() {
  return kAgentTypes;
}
std::span<const std::string_view> server_message_types() {
  return kServerTypes;
}
std::span<const std::string_view> stream_client_message_types() {
  return kStreamClientTypes;
}
std::span<const std::string_view> stream_server_message_types() {
  return kStreamServerTypes;
}

std::string encode(const AgentMessage& message) {
  return std::visit([](const auto& m) { return to_json(m).dump(); }, message);
}
std::string encode(const ServerMessage& message) {
  return std::visit([](const auto& m) { return to_json(m).dump(); }, message);
}

std::string_view type_name(const AgentMessage& message) {
  return kAgentTypes[message.index()];
}
std::optional<std::int64_t> sequence_number(const AgentMessage& message) {
  if (const auto* s = std::get_if<Samples>(&message)) return s->seq;
  if (const auto* f = std::get_if<Fault>(&message)) return f->seq;
  if (const auto* d = std::get_if<ExperimentDone>(&message)) return d->seq;
  return std::nullopt;
}

std::string_view type_name(const ServerMessage& message) {
  return kServerTypes[message.index()];
}

AgentMessage decode_agent_message(std::string_view text) {
  std::string type;
  const json j = parse_object(text, type);
  Fields in(j, "");
  AgentMessage out;
  if (type == "hello") {
    Hello m;
    m.bench = in.string("bench", 100);
    m.protocol_version = static_cast<int>(in.integer("protocol_version", 1));
    m.driver = in.string("driver", 20);
    const json& caps = in.required("capabilities");
    if (!caps.is_array() || caps.size() > 32) invalid("capabilities", "expected an array");
    for (std::size_t i = 0; i < caps.size(); ++i) {
      m.capabilities.push_back(
          Fields::as_string(caps[i], "capabilities[" + std::to_string(i) + "]", 50));
    }
    m.operating_point = translated([&] {
      return operating_point_from_json(in.required("operating_point"), "operating_point");
    });
    m.period_s = in.number("period_s");
    if (!(m.period_s > 0.0)) invalid("period_s", "must be > 0");
    m.last_acked_seq = in.integer("last_acked_seq");
    out = std::move(m);
  } else if (type == "samples") {
    Samples m;
    m.seq = in.integer("seq", 1);
    m.experiment_id = in.integer("experiment_id", 1);
    m.first_tick = in.integer("first_tick");
    m.r = in.numbers("r", kMaxBatchTicks);
    m.u = in.numbers("u", kMaxBatchTicks);
    m.y_time = in.numbers("y_time", kMaxBatchTicks);
    m.y = in.numbers("y", kMaxBatchTicks);
    if (m.r.empty()) invalid("r", "a batch holds at least one tick");
    if (m.u.size() != m.r.size()) invalid("u", "must have as many values as r");
    if (m.y.size() != m.y_time.size()) invalid("y", "must have as many values as y_time");
    for (std::size_t i = 1; i < m.y_time.size(); ++i) {
      if (!(m.y_time[i] > m.y_time[i - 1])) {
        invalid("y_time[" + std::to_string(i) + "]", "measurement times must increase");
      }
    }
    out = std::move(m);
  } else if (type == "status") {
    Status m;
    m.activity = in.string("activity", 20);
    if (m.activity != "idle" && m.activity != "experiment") {
      invalid("activity", "must be idle or experiment");
    }
    m.experiment_id = in.optional_integer("experiment_id", 1);
    m.progress = in.number("progress");
    if (m.progress < 0.0 || m.progress > 1.0) invalid("progress", "must be within 0..1");
    m.controller = in.string("controller", 20);
    m.controller_version = in.integer("controller_version");
    m.operating_point = translated([&] {
      return operating_point_from_json(in.required("operating_point"), "operating_point");
    });
    m.loop = stats_from_json(in.required("loop"), "loop");
    m.unacked_batches = in.integer("unacked_batches");
    m.realtime_priority = in.optional_bool("realtime_priority", false);
    if (const json* url = in.find("server_url")) {
      m.server_url = Fields::as_string(*url, "server_url", 300);
    }
    m.failovers = in.optional_integer("failovers");
    out = std::move(m);
  } else if (type == "fault") {
    Fault m;
    m.seq = in.integer("seq", 1);
    m.reason = in.string("reason", 50);
    m.tick = in.integer("tick");
    m.experiment_id = in.optional_integer("experiment_id", 1);
    m.controller_version = in.integer("controller_version");
    out = std::move(m);
  } else if (type == "experiment_done") {
    ExperimentDone m;
    m.seq = in.integer("seq", 1);
    m.experiment_id = in.integer("experiment_id", 1);
    m.status = in.string("status", 20);
    if (m.status != "complete" && m.status != "failed" && m.status != "stopped") {
      invalid("status", "must be complete, failed or stopped");
    }
    m.reason = in.optional_string("reason", "", 1000);
    m.tick_count = in.integer("tick_count");
    m.measurement_count = in.integer("measurement_count");
    m.checksum = in.string("checksum", 64);
    out = std::move(m);
  } else if (type == "controller_ack") {
    ControllerAck m;
    m.deployment_id = in.integer("deployment_id", 1);
    m.version = in.integer("version", 1);
    const json& accepted = in.required("accepted");
    if (!accepted.is_boolean()) invalid("accepted", "expected true or false");
    m.accepted = accepted.get<bool>();
    m.reason = in.optional_string("reason", "", 1000);
    out = std::move(m);
  } else if (type == "telemetry") {
    Telemetry m;
    m.t0_s = in.number("t0_s");
    m.dt_s = in.number("dt_s");
    if (!(m.dt_s > 0.0)) invalid("dt_s", "must be > 0");
    m.r = in.numbers("r", kMaxBatchTicks);
    m.u = in.numbers("u", kMaxBatchTicks);
    // y may hold null: the held measurement of a dead sensor is not a number.
    const json& y = in.required("y");
    if (!y.is_array() || y.size() > kMaxBatchTicks) invalid("y", "expected an array");
    for (std::size_t i = 0; i < y.size(); ++i) {
      m.y.push_back(y[i].is_null() ? std::numeric_limits<double>::quiet_NaN()
                                   : Fields::as_number(y[i], "y[" + std::to_string(i) + "]"));
    }
    if (m.u.size() != m.r.size() || m.y.size() != m.r.size()) {
      invalid("u", "r, u and y must have the same length");
    }
    m.experiment_id = in.optional_integer("experiment_id", 1);
    m.first_tick = in.optional_integer("first_tick");
    if (m.first_tick && !m.experiment_id) invalid("first_tick", "only with experiment_id");
    out = std::move(m);
  } else if (type == "error") {
    out = error_from(in);
  } else {
    throw ProtocolError("unknown_type", "type: unknown message type '" + type.substr(0, 50) + "'");
  }
  in.done();
  return out;
}

ServerMessage decode_server_message(std::string_view text) {
  std::string type;
  const json j = parse_object(text, type);
  Fields in(j, "");
  ServerMessage out;
  if (type == "welcome") {
    Welcome m;
    m.bench_id = in.integer("bench_id", 1);
    m.last_seq = in.integer("last_seq");
    m.heartbeat_s = in.number("heartbeat_s");
    out = m;
  } else if (type == "ack") {
    Ack m;
    m.seq = in.integer("seq", 1);
    m.duplicate = in.optional_bool("duplicate", false);
    out = m;
  } else if (type == "start_experiment") {
    StartExperiment m;
    m.experiment_id = in.integer("experiment_id", 1);
    m.plan = translated([&] { return plan_from_json(in.required("plan"), "plan"); });
    m.seed = static_cast<std::uint64_t>(in.integer("seed"));
    out = std::move(m);
  } else if (type == "stop") {
    Stop m;
    m.experiment_id = in.optional_integer("experiment_id", 1);
    out = m;
  } else if (type == "deploy_controller") {
    DeployController m;
    m.deployment_id = in.integer("deployment_id", 1);
    m.version = in.integer("version", 1);
    m.controller =
        translated([&] { return controller_from_json(in.required("controller"), "controller"); });
    out = std::move(m);
  } else if (type == "set_operating_point") {
    SetOperatingPoint m;
    m.operating_point = translated([&] {
      return operating_point_from_json(in.required("operating_point"), "operating_point");
    });
    out = m;
  } else if (type == "error") {
    out = error_from(in);
  } else {
    throw ProtocolError("unknown_type", "type: unknown message type '" + type.substr(0, 50) + "'");
  }
  in.done();
  return out;
}

// ---- plans and operating points -----------------------------------------------------------

json operating_point_to_json(const sim::OperatingPoint& op) {
  return {{"rpm", op.rpm}, {"oil_psi", op.oil_psi}, {"oil_temp_c", op.oil_temp_c}};
}

sim::OperatingPoint operating_point_from_json(const json& j, const std::string& field) {
  if (!j.is_object()) throw JsonError(field + ": expected an object");
  sim::OperatingPoint op;
  for (const auto& [key, value] : j.items()) {
    if (key != "rpm" && key != "oil_psi" && key != "oil_temp_c") {
      throw JsonError(field + "." + key + ": unknown field");
    }
  }
  if (j.contains("rpm")) op.rpm = number_from_json(j, "rpm", field);
  if (j.contains("oil_psi")) op.oil_psi = number_from_json(j, "oil_psi", field);
  if (j.contains("oil_temp_c")) op.oil_temp_c = number_from_json(j, "oil_temp_c", field);
  try {
    sim::validate(op);
  } catch (const InvalidArgument& e) {
    throw JsonError(field + ": " + e.what());
  }
  return op;
}

json plan_to_json(const sim::ExperimentPlan& plan) {
  json j;
  if (const auto* p = std::get_if<sim::PrbsIdPlan>(&plan.kind)) {
    j = {{"kind", "prbs_id"},
         {"kp", p->kp},
         {"prbs_order", p->prbs_order},
         {"amplitude_deg", p->amplitude_deg},
         {"nominal_deg", p->nominal_deg},
         {"periods", p->periods},
         {"hold", p->hold},
         {"settle_s", p->settle_s}};
  } else if (const auto* s = std::get_if<sim::StepTestPlan>(&plan.kind)) {
    j = {{"kind", "step_test"},
         {"controller", controller_to_json(s->controller)},
         {"steps_deg", s->steps_deg},
         {"hold_s", s->hold_s},
         {"settle_s", s->settle_s}};
  } else {
    const auto& o = std::get<sim::OpenLoopPlan>(plan.kind);
    j = {{"kind", "open_loop"},
         {"volts", o.volts},
         {"switch_times_s", o.switch_times_s},
         {"duration_s", o.duration_s}};
  }
  j["u0"] = plan.u0;
  if (plan.duration_s && !std::holds_alternative<sim::OpenLoopPlan>(plan.kind)) {
    j["duration_s"] = *plan.duration_s;
  }
  return j;
}

sim::ExperimentPlan plan_from_json(const json& j, const std::string& field) {
  if (!j.is_object()) throw JsonError(field + ": expected an object");
  auto number = [&](const char* key, double fallback) {
    return j.contains(key) && !j[key].is_null() ? number_from_json(j, key, field) : fallback;
  };
  auto integer = [&](const char* key, int fallback) {
    if (!j.contains(key) || j[key].is_null()) return fallback;
    if (!j[key].is_number_integer() || j[key].get<std::int64_t>() < 1 ||
        j[key].get<std::int64_t>() > 1000000) {
      throw JsonError(field + "." + key + ": expected a positive integer");
    }
    return static_cast<int>(j[key].get<std::int64_t>());
  };
  auto numbers = [&](const char* key, std::vector<double> fallback) {
    if (!j.contains(key) || j[key].is_null()) return fallback;
    try {
      return Fields::as_numbers(j[key], field + "." + key, 1000);
    } catch (const ProtocolError& e) {
      throw JsonError(e.what());
    }
  };
  if (!j.contains("kind") || !j["kind"].is_string()) {
    throw JsonError(field + ".kind: expected prbs_id, step_test or open_loop");
  }
  const std::string kind = j["kind"].get<std::string>();
  std::vector<std::string_view> allowed = {"kind", "u0", "duration_s"};
  sim::ExperimentPlan plan;
  if (kind == "prbs_id") {
    sim::PrbsIdPlan p;
    p.kp = number("kp", p.kp);
    p.prbs_order = integer("prbs_order", p.prbs_order);
    // Only the orders the generator has feedback taps for; named here, not left to
    // sim::validate, so that the field in the error is the order's.
    if (!ident::prbs_order_supported(p.prbs_order)) {
      throw JsonError(
          field + ".prbs_order: PRBS order must be in " + std::to_string(ident::kMinPrbsOrder) +
          " ... " + std::to_string(ident::kMaxPrbsOrder) +
          " (the orders the generator has feedback taps for), got " + std::to_string(p.prbs_order));
    }
    p.amplitude_deg = number("amplitude_deg", p.amplitude_deg);
    p.nominal_deg = number("nominal_deg", p.nominal_deg);
    p.periods = integer("periods", p.periods);
    p.hold = integer("hold", p.hold);
    p.settle_s = number("settle_s", p.settle_s);
    plan.kind = p;
    allowed.insert(allowed.end(), {"kp", "prbs_order", "amplitude_deg", "nominal_deg", "periods",
                                   "hold", "settle_s"});
  } else if (kind == "step_test") {
    sim::StepTestPlan s;
    if (!j.contains("controller") || j["controller"].is_null()) {
      throw JsonError(field + ".controller: missing (the controller the step test runs)");
    }
    s.controller = controller_from_json(j["controller"], field + ".controller");
    s.steps_deg = numbers("steps_deg", s.steps_deg);
    s.hold_s = number("hold_s", s.hold_s);
    s.settle_s = number("settle_s", s.settle_s);
    plan.kind = std::move(s);
    allowed.insert(allowed.end(), {"controller", "steps_deg", "hold_s", "settle_s"});
  } else if (kind == "open_loop") {
    sim::OpenLoopPlan o;
    o.volts = numbers("volts", o.volts);
    o.switch_times_s = numbers("switch_times_s", o.switch_times_s);
    o.duration_s = number("duration_s", o.duration_s);
    plan.kind = std::move(o);
    allowed.insert(allowed.end(), {"volts", "switch_times_s"});
  } else {
    throw JsonError(field + ".kind: expected prbs_id, step_test or open_loop, got '" +
                    kind.substr(0, 50) + "'");
  }
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (auto a : allowed) known = known || a == key;
    if (!known) throw JsonError(field + "." + key + ": unknown field for a " + kind + " plan");
  }
  plan.u0 = number("u0", plan.u0);
  if (!std::holds_alternative<sim::OpenLoopPlan>(plan.kind) && j.contains("duration_s") &&
      !j["duration_s"].is_null()) {
    plan.duration_s = number_from_json(j, "duration_s", field);
  }
  try {
    sim::validate(plan);
  } catch (const InvalidArgument& e) {
    throw JsonError(field + ": " + e.what());
  }
  return plan;
}

// ---- live frames ----------------------------------------------------------------------------

json telemetry_to_json(const Telemetry& m) {
  json y = json::array();
  for (double v : m.y) y.push_back(std::isfinite(v) ? json(v) : json(nullptr));
  json j = {{"type", "telemetry"}, {"t0_s", m.t0_s}, {"dt_s", m.dt_s}, {"r", m.r}, {"u", m.u},
            {"y", std::move(y)}};
  if (m.experiment_id) j["experiment_id"] = *m.experiment_id;
  if (m.first_tick) j["first_tick"] = *m.first_tick;
  return j;
}

bool continues(const Telemetry& frame, const Telemetry& next) {
  if (frame.r.empty() || next.dt_s != frame.dt_s) return false;
  if (next.experiment_id != frame.experiment_id) return false;
  if (next.first_tick.has_value() != frame.first_tick.has_value()) return false;
  const auto size = static_cast<std::int64_t>(frame.r.size());
  if (frame.first_tick && *next.first_tick != *frame.first_tick + size) return false;
  const double end = frame.t0_s + frame.dt_s * static_cast<double>(frame.r.size());
  return std::abs(next.t0_s - end) < 0.25 * frame.dt_s;
}

void append(Telemetry& frame, const Telemetry& next) {
  if (frame.r.empty()) {
    frame.t0_s = next.t0_s;
    frame.dt_s = next.dt_s;
    frame.experiment_id = next.experiment_id;
    frame.first_tick = next.first_tick;
  }
  frame.r.insert(frame.r.end(), next.r.begin(), next.r.end());
  frame.u.insert(frame.u.end(), next.u.begin(), next.u.end());
  frame.y.insert(frame.y.end(), next.y.begin(), next.y.end());
}

std::int64_t keep_last(Telemetry& frame, std::size_t n) {
  if (frame.r.size() <= n) return 0;
  const auto drop = static_cast<std::ptrdiff_t>(frame.r.size() - n);
  frame.t0_s += frame.dt_s * static_cast<double>(drop);
  if (frame.first_tick) *frame.first_tick += drop;
  frame.r.erase(frame.r.begin(), frame.r.begin() + drop);
  frame.u.erase(frame.u.begin(), frame.u.begin() + drop);
  frame.y.erase(frame.y.begin(), frame.y.begin() + drop);
  return drop;
}

// ---- checksum -------------------------------------------------------------------------------

std::uint64_t SampleChecksum::mix(std::uint64_t h, double x) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  for (int i = 0; i < 8; ++i) {
    h ^= (bits >> (8 * i)) & 0xffu;  // little-endian byte order whatever the host
    h *= 1099511628211ull;
  }
  return h;
}

void SampleChecksum::add_tick(double r, double u) {
  ticks_ = mix(mix(ticks_, r), u);
}

void SampleChecksum::add_measurement(double t, double y) {
  measurements_ = mix(mix(measurements_, t), y);
}

std::string SampleChecksum::hex() const {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%016llx:%016llx", static_cast<unsigned long long>(ticks_),
                static_cast<unsigned long long>(measurements_));
  return buffer;
}

}  // namespace vvt::api::agent
