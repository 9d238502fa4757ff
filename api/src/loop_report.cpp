#include "vvt/api/loop_report.hpp"

#include <algorithm>
#include <string>

#include "vvt/api/controller_json.hpp"
#include "vvt/control/controller.hpp"
#include "vvt/control/loop_analysis.hpp"
#include "vvt/control/step_metrics.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::api {

namespace {

control::StepMetrics metrics_of(const control::StepSimulation& s, double step, double band,
                                double window, double u_reference) {
  control::StepMetricsOptions o;
  o.y_initial = 0.0;
  o.y_final = step;
  o.band_deg = band;
  o.effort_window_s = window;
  o.u_reference = u_reference;
  return control::step_metrics(s.t, s.y, s.u, o);
}

// Every stride-th sample (and the last), so that a plot gets at most kTrajectoryPoints + 1.
nlohmann::json trajectory_json(const control::StepSimulation& s) {
  const Eigen::Index n = s.t.size();
  const Eigen::Index stride =
      std::max<Eigen::Index>(1, (n + kTrajectoryPoints - 1) / kTrajectoryPoints);
  nlohmann::json t = nlohmann::json::array(), r = t, y = t, u = t;
  for (Eigen::Index k = 0; k < n; k += stride) {
    t.push_back(s.t(k));
    r.push_back(s.r(k));
    y.push_back(s.y(k));
    u.push_back(s.u(k));
  }
  if (n > 0 && (n - 1) % stride != 0) {
    t.push_back(s.t(n - 1));
    r.push_back(s.r(n - 1));
    y.push_back(s.y(n - 1));
    u.push_back(s.u(n - 1));
  }
  return {{"t", t}, {"r", r}, {"y", y}, {"u", u}, {"stride", stride}};
}

}  // namespace

nlohmann::json loop_report(const lti::StateSpace& plant, const control::Controller& controller,
                           const LoopReportOptions& options) {
  if (options.step_deg == 0.0) throw InvalidArgument("step must be nonzero");
  if (!(options.duration_s > 0.0)) throw InvalidArgument("duration must be positive");
  if (!(options.band_deg > 0.0)) throw InvalidArgument("band must be positive");
  if (!plant.is_siso()) throw InvalidArgument("model must be SISO");

  // The linear loop in the model's own domain.
  lti::StateSpace k;
  if (plant.is_discrete()) {
    k = control::controller_at_period(
        controller.continuous ? *controller.continuous : controller.discrete, plant.ts);
  } else {
    if (!controller.continuous) {
      throw InvalidArgument("controller has no continuous part: analyse it with a discrete model");
    }
    k = *controller.continuous;
  }
  const control::LoopAnalysis loop = control::analyze_loop(plant, k);
  nlohmann::json out;
  out["domain"] = plant.is_discrete() ? "discrete" : "continuous";
  out["loop"] = loop_analysis_to_json(loop);
  const double dt = plant.is_discrete() ? plant.ts : 1e-4;
  if (loop.stable) {
    const auto sim =
        control::simulate_linear_step(plant, k, options.step_deg, options.duration_s, dt);
    out["step"] = {
        {"amplitude_deg", options.step_deg},
        {"duration_s", options.duration_s},
        {"dt_s", dt},
        {"metrics", step_metrics_to_json(metrics_of(sim, options.step_deg, options.band_deg,
                                                    options.duration_s, 0.0))}};
    if (options.trajectory) out["step"]["trajectory"] = trajectory_json(sim);
  } else {
    out["step"] = nullptr;  // an unstable loop has no step metrics
  }

  if (options.sampled) {
    control::SampledLoopOptions o;
    o.step_deg = options.step_deg;
    o.duration_s = options.duration_s;
    o.ratio = options.ratio;
    o.quant_deg = options.quant_deg;
    o.u0 = options.u0;
    control::Limits limits = controller.limits;
    if (options.u_min) limits.u_min = *options.u_min;
    if (options.u_max) limits.u_max = *options.u_max;
    if (o.ratio < 1) throw InvalidArgument("ratio must be >= 1");
    if (o.quant_deg < 0.0) throw InvalidArgument("quant must be >= 0");
    if (!(limits.u_min < limits.u_max)) throw InvalidArgument("u_min must be below u_max");
    const lti::StateSpace plant_d =
        plant.is_discrete() ? plant
                            : lti::c2d(plant, controller.discrete.ts, lti::Discretization::zoh);
    const control::LoopAnalysis sampled_loop = control::analyze_loop(plant_d, controller.discrete);
    const control::MultirateStability multirate =
        control::analyze_multirate_loop(plant_d, controller.discrete, o.ratio);
    const auto sim = control::simulate_sampled_step(plant, controller.discrete, limits, o);
    const double u_start = std::clamp(o.u0, limits.u_min, limits.u_max);
    out["sampled"] = {
        {"ts_s", controller.discrete.ts},
        {"ratio", o.ratio},
        {"quant_deg", o.quant_deg},
        {"u0", o.u0},
        {"limits", {{"u_min", limits.u_min}, {"u_max", limits.u_max}}},
        {"loop", loop_analysis_to_json(sampled_loop)},
        {"multirate",
         {{"ratio", multirate.ratio},
          {"period_s", multirate.period_s},
          {"spectral_radius", multirate.spectral_radius},
          {"stable", multirate.stable}}},
        {"metrics", step_metrics_to_json(metrics_of(sim, options.step_deg, options.band_deg,
                                                    options.duration_s, u_start))}};
    if (options.trajectory) out["sampled"]["trajectory"] = trajectory_json(sim);
  }
  return out;
}

}  // namespace vvt::api
