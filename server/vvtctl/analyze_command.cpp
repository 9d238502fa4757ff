// vvtctl analyze (--model M.json | --num .. --den .. [--model-ts T]) --controller C.json
//                [--step 20] [--duration 3] [--band 1]
//                [--sampled [--ratio 4] [--quant 1] [--umin 0] [--umax 5] [--u0 2.5]]
// Prints stability, closed-loop poles, margins and step metrics as JSON. The linear analysis uses
// the controller's continuous part with a continuous model and its discrete part with a discrete
// model; --sampled adds the bench loop (5 ms executor, held and quantised measurement, limits).

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>

#include "arguments.hpp"
#include "commands.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/control/loop_analysis.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/control/step_metrics.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvtctl_model_input.hpp"

namespace vvtctl {

namespace {

vvt::control::StepMetrics metrics_of(const vvt::control::StepSimulation& s, double step,
                                     double band, double window, double u_reference) {
  vvt::control::StepMetricsOptions o;
  o.y_initial = 0.0;
  o.y_final = step;
  o.band_deg = band;
  o.effort_window_s = window;
  o.u_reference = u_reference;
  return vvt::control::step_metrics(s.t, s.y, s.u, o);
}

}  // namespace

int analyze_command(Args args) {
  const ParsedArguments parsed(args,
                               {"model", "num", "den", "model-ts", "controller", "step", "duration",
                                "band", "ratio", "quant", "umin", "umax", "u0"},
                               {"sampled"});
  if (!parsed.positional().empty())
    throw UsageError("unexpected argument '" + parsed.positional()[0] + "'");
  const auto controller_path = parsed.value("controller");
  if (!controller_path) throw UsageError("--controller C.json is required");
  const bool sampled = parsed.has("sampled");
  for (const char* opt : {"ratio", "quant", "umin", "umax", "u0"}) {
    if (!sampled && parsed.has(opt)) throw UsageError(std::string("--") + opt + " needs --sampled");
  }
  const double step = parsed.number("step").value_or(20.0);
  if (step == 0.0) throw UsageError("--step must be nonzero");
  const double duration = parsed.number("duration").value_or(3.0);
  if (!(duration > 0.0)) throw UsageError("--duration must be positive");
  const double band = parsed.number("band").value_or(1.0);
  if (!(band > 0.0)) throw UsageError("--band must be positive");

  const vvt::lti::StateSpace plant = read_model_input(parsed);
  vvt::control::Controller controller;
  try {
    controller = vvt::api::controller_from_json(read_json_file(*controller_path, "controller"),
                                                "controller");
  } catch (const vvt::api::JsonError& e) {
    throw std::runtime_error(*controller_path + ": " + e.what());
  }
  if (!plant.is_siso()) throw std::runtime_error("model must be SISO");

  // The linear loop in the model's own domain.
  vvt::lti::StateSpace k;
  if (plant.is_discrete()) {
    k = vvt::control::controller_at_period(
        controller.has_continuous() ? controller.continuous : controller.discrete, plant.ts);
  } else {
    if (!controller.has_continuous()) {
      throw std::runtime_error(
          "controller has no continuous part: analyse it with a discrete model");
    }
    k = controller.continuous;
  }
  const vvt::control::LoopAnalysis loop = vvt::control::analyze_loop(plant, k);
  nlohmann::json out;
  out["domain"] = plant.is_discrete() ? "discrete" : "continuous";
  out["loop"] = vvt::api::loop_analysis_to_json(loop);
  const double dt = plant.is_discrete() ? plant.ts : 1e-4;
  if (loop.stable) {
    const auto sim = vvt::control::simulate_linear_step(plant, k, step, duration, dt);
    out["step"] = {
        {"amplitude_deg", step},
        {"duration_s", duration},
        {"dt_s", dt},
        {"metrics", vvt::api::step_metrics_to_json(metrics_of(sim, step, band, duration, 0.0))}};
  } else {
    out["step"] = nullptr;  // an unstable loop has no step metrics
  }

  if (sampled) {
    vvt::control::SampledLoopOptions o;
    o.step_deg = step;
    o.duration_s = duration;
    o.ratio = parsed.integer("ratio").value_or(4);
    o.quant_deg = parsed.number("quant").value_or(1.0);
    o.u0 = parsed.number("u0").value_or(2.5);
    vvt::control::Limits limits = controller.limits;
    if (auto v = parsed.number("umin")) limits.u_min = *v;
    if (auto v = parsed.number("umax")) limits.u_max = *v;
    if (o.ratio < 1) throw UsageError("--ratio must be >= 1");
    if (o.quant_deg < 0.0) throw UsageError("--quant must be >= 0");
    if (!(limits.u_min < limits.u_max)) throw UsageError("--umin must be below --umax");
    const vvt::lti::StateSpace plant_d =
        plant.is_discrete()
            ? plant
            : vvt::lti::c2d(plant, controller.discrete.ts, vvt::lti::Discretization::zoh);
    const vvt::control::LoopAnalysis sampled_loop =
        vvt::control::analyze_loop(plant_d, controller.discrete);
    const auto sim = vvt::control::simulate_sampled_step(plant, controller.discrete, limits, o);
    const double u_start = std::clamp(o.u0, limits.u_min, limits.u_max);
    out["sampled"] = {{"ts_s", controller.discrete.ts},
                      {"ratio", o.ratio},
                      {"quant_deg", o.quant_deg},
                      {"u0", o.u0},
                      {"limits", {{"u_min", limits.u_min}, {"u_max", limits.u_max}}},
                      {"loop", vvt::api::loop_analysis_to_json(sampled_loop)},
                      {"metrics", vvt::api::step_metrics_to_json(
                                      metrics_of(sim, step, band, duration, u_start))}};
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace vvtctl
