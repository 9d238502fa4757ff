// vvtctl simulate: runs an experiment plan on the simulated phaser (accelerated time) and writes
// the experiment CSV to stdout.
//
//   vvtctl simulate --plan prbs_id|step_test|open_loop [plan options] --rpm R --oil-psi P
//                   [--oil-temp T] [--seed S] [--duration D] [--u0 V]
//   open_loop: --volts V0,V1[,...] --switch-at T[,...]
//   prbs_id:   --kp 0.1 --prbs-order 13 --amplitude 12 --nominal 14 --periods 1 --settle 2
//   step_test: (--controller C.json | --pi KP,KI) --steps 0,20,0 --hold 3 [--settle 1]

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include "arguments.hpp"
#include "commands.hpp"

#include "vvt/api/controller_json.hpp"
#include "vvt/api/experiment_csv.hpp"
#include "vvt/control/pi_controller.hpp"
#include "vvt/error.hpp"
#include "vvt/sim/control_loop.hpp"
#include "vvt/sim/experiment_runner.hpp"

namespace vvtctl {

namespace {

std::string format_number(double x) {
  std::ostringstream out;
  out.precision(15);
  out << x;
  return out.str();
}

int positive_integer(const ParsedArguments& args, const std::string& name, int fallback) {
  const auto value = args.integer(name);
  if (!value) return fallback;
  if (*value < 1) throw UsageError("--" + name + " must be a positive integer");
  return *value;
}

vvt::sim::PrbsIdPlan prbs_plan(const ParsedArguments& args) {
  vvt::sim::PrbsIdPlan plan;
  plan.kp = args.number("kp").value_or(plan.kp);
  plan.prbs_order = positive_integer(args, "prbs-order", plan.prbs_order);
  plan.amplitude_deg = args.number("amplitude").value_or(plan.amplitude_deg);
  plan.nominal_deg = args.number("nominal").value_or(plan.nominal_deg);
  plan.periods = positive_integer(args, "periods", plan.periods);
  plan.hold = positive_integer(args, "prbs-hold", plan.hold);
  plan.settle_s = args.number("settle").value_or(plan.settle_s);
  return plan;
}

vvt::sim::StepTestPlan step_plan(const ParsedArguments& args, double period_s) {
  vvt::sim::StepTestPlan plan;
  if (args.has("controller") == args.has("pi")) {
    throw UsageError("step_test needs exactly one of --controller C.json or --pi KP,KI");
  }
  if (args.has("pi")) {
    const auto gains = *args.numbers("pi");
    if (gains.size() != 2) throw UsageError("--pi takes two numbers: KP,KI");
    plan.controller = vvt::control::pi_controller(gains[0], gains[1], period_s);
  } else {
    const std::string path = *args.value("controller");
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open controller file '" + path + "'");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error("controller file '" + path + "' is not valid JSON: " + e.what());
    }
    plan.controller = vvt::api::controller_from_json(j);
  }
  if (args.has("steps")) plan.steps_deg = *args.numbers("steps");
  plan.hold_s = args.number("hold").value_or(plan.hold_s);
  plan.settle_s = args.number("settle").value_or(plan.settle_s);
  return plan;
}

vvt::sim::OpenLoopPlan open_loop_plan(const ParsedArguments& args) {
  vvt::sim::OpenLoopPlan plan;
  if (args.has("volts")) plan.volts = *args.numbers("volts");
  if (args.has("switch-at")) {
    plan.switch_times_s = *args.numbers("switch-at");
  } else if (plan.volts.size() == 1) {
    plan.switch_times_s.clear();
  }
  plan.duration_s = args.number("duration").value_or(plan.duration_s);
  return plan;
}

}  // namespace

int simulate_command(Args raw) {
  const ParsedArguments args(
      raw, {"plan",    "rpm",     "oil-psi",      "oil-temp", "seed",       "duration",
            "u0",      "volts",   "switch-at",    "kp",       "prbs-order", "amplitude",
            "nominal", "periods", "prbs-hold",    "settle",   "controller", "pi",
            "steps",   "hold",    "initial-phase"},
      {});
  if (!args.positional().empty()) {
    throw UsageError("unexpected argument '" + args.positional().front() + "'");
  }
  const auto plan_name = args.value("plan");
  if (!plan_name) throw UsageError("--plan prbs_id|step_test|open_loop is required");
  if (!args.has("rpm") || !args.has("oil-psi")) {
    throw UsageError("--rpm and --oil-psi are required");
  }

  vvt::sim::SimulationSetup setup;
  setup.operating_point.rpm = *args.number("rpm");
  setup.operating_point.oil_psi = *args.number("oil-psi");
  setup.operating_point.oil_temp_c = args.number("oil-temp").value_or(90.0);
  if (args.has("seed")) {
    const double seed = *args.number("seed");
    if (!(seed >= 0.0 && seed < 9.007199254740992e15 && seed == std::floor(seed))) {
      throw UsageError("--seed must be a non-negative integer");
    }
    setup.seed = static_cast<std::uint64_t>(seed);
  }
  setup.initial_phase_deg = args.number("initial-phase").value_or(0.0);

  vvt::sim::ExperimentPlan plan;
  plan.u0 = args.number("u0").value_or(plan.u0);
  if (*plan_name == "prbs_id") {
    plan.kind = prbs_plan(args);
    if (args.has("duration")) plan.duration_s = *args.number("duration");
  } else if (*plan_name == "step_test") {
    plan.kind = step_plan(args, setup.period_s);
    if (args.has("duration")) plan.duration_s = *args.number("duration");
  } else if (*plan_name == "open_loop") {
    plan.kind = open_loop_plan(args);
  } else {
    throw UsageError("unknown plan '" + *plan_name + "' (prbs_id, step_test, open_loop)");
  }

  vvt::sim::ExperimentResult result;
  try {
    result = vvt::sim::run_experiment(plan, setup);
  } catch (const vvt::InvalidArgument& e) {
    throw UsageError(e.what());
  }

  vvt::api::ExperimentMetadata meta;
  meta.input_period_s = result.record.input_period_s;
  meta.rpm = result.operating_point.rpm;
  meta.oil_psi = result.operating_point.oil_psi;
  meta.oil_temp_c = result.operating_point.oil_temp_c;
  meta.bench = "sim";
  if (result.kp) meta.kp = *result.kp;
  meta.other["plan"] = result.plan;
  meta.other["seed"] = std::to_string(result.seed);
  meta.other["u0"] = format_number(result.u0);
  if (const auto* p = std::get_if<vvt::sim::PrbsIdPlan>(&plan.kind)) {
    meta.other["prbs_order"] = std::to_string(p->prbs_order);
    meta.other["prbs_amplitude_deg"] = format_number(p->amplitude_deg);
    meta.other["nominal_deg"] = format_number(p->nominal_deg);
    meta.other["settle_s"] = format_number(p->settle_s);
  }
  if (result.fallback != vvt::sim::FallbackReason::none) {
    meta.other["fallback"] = std::string(vvt::sim::to_string(result.fallback));
    meta.other["fallback_time_s"] = format_number(result.fallback_time_s.value_or(0.0));
    std::cerr << "vvtctl simulate: controller fell back to the baseline PI ("
              << vvt::sim::to_string(result.fallback) << ")\n";
  }
  vvt::api::write_experiment_csv(std::cout, meta, result.record, !result.measurements_on_grid);
  std::cout.flush();
  return std::cout ? 0 : 1;
}

}  // namespace vvtctl
