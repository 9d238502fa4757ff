#include "vvt/sim/experiment_runner.hpp"

#include <cmath>
#include <vector>

#include "vvt/error.hpp"
#include "vvt/lti/state_space.hpp"
#include "vvt/sim/phaser_model.hpp"

namespace vvt::sim {

namespace {

// The discrete controller a closed-loop plan runs (P gain for prbs_id).
lti::StateSpace plan_controller(const ExperimentPlan& plan, double period_s) {
  if (const auto* p = std::get_if<PrbsIdPlan>(&plan.kind)) {
    return lti::static_gain(Eigen::MatrixXd::Constant(1, 1, p->kp), period_s);
  }
  return std::get<StepTestPlan>(plan.kind).controller.discrete;
}

}  // namespace

ExperimentResult run_experiment(const ExperimentPlan& plan, const SimulationSetup& setup) {
  validate(plan);
  if (!(std::isfinite(setup.period_s) && setup.period_s > 0.0)) {
    throw InvalidArgument("simulation: control period must be > 0 s");
  }
  PhaserModel phaser(setup.parameters, setup.operating_point, setup.seed, setup.initial_phase_deg);
  const long substeps = phaser.steps_for(setup.period_s);
  if (substeps < 1 || std::abs(static_cast<double>(substeps) * setup.parameters.internal_step_s -
                               setup.period_s) > 1e-9) {
    throw InvalidArgument(
        "simulation: the control period must be a whole number of internal steps");
  }

  const Eigen::VectorXd schedule = plan_schedule(plan, setup.period_s);
  const long n = schedule.size();
  const bool open_loop = std::holds_alternative<OpenLoopPlan>(plan.kind);

  ExperimentResult result;
  result.plan = std::string(plan_name(plan));
  result.operating_point = setup.operating_point;
  result.u0 = plan.u0;
  result.seed = setup.seed;
  if (const auto* p = std::get_if<PrbsIdPlan>(&plan.kind)) result.kp = p->kp;
  result.record.input_period_s = setup.period_s;
  result.record.r.resize(n);
  result.record.u.resize(n);
  result.true_phase_deg.resize(n);
  std::vector<double> y_time, y;
  y_time.reserve(static_cast<std::size_t>(n));
  y.reserve(static_cast<std::size_t>(n));

  std::optional<ControlLoop> loop;
  if (!open_loop) {
    ControlLoopOptions options;
    options.period_s = setup.period_s;
    options.u0 = plan.u0;
    options.saturation_limit_s = setup.saturation_limit_s;
    if (const auto* s = std::get_if<StepTestPlan>(&plan.kind))
      options.limits = s->controller.limits;
    loop.emplace(plan_controller(plan, setup.period_s), options);
  }

  // Held measurement: the sensor reading of the initial phase until the first cam event.
  const double resolution = setup.parameters.sensor_resolution_deg;
  double held = resolution * std::floor(setup.initial_phase_deg / resolution + 0.5);
  bool recording = false;
  double record_start_s = 0.0;
  const double period = setup.period_s;
  auto on_measurement = [&](const CamMeasurement& m) {
    held = m.phase_deg;
    if (recording) {
      const double t = m.time_s - record_start_s;
      // Keep measurements strictly inside the record and strictly increasing.
      if (t >= 0.0 && t < static_cast<double>(n) * period &&
          (y_time.empty() || t > y_time.back())) {
        y_time.push_back(t);
        y.push_back(m.phase_deg);
      }
    }
  };
  auto run_tick = [&](double value) {
    const double command = open_loop ? value : loop->tick(value, held);
    phaser.set_command(command);
    for (long i = 0; i < substeps; ++i) {
      if (auto m = phaser.step()) on_measurement(*m);
    }
    return command;
  };

  const long settle_ticks = std::lround(settle_duration_s(plan) / period);
  const double settle_value = settle_reference(plan);
  for (long k = 0; k < settle_ticks; ++k) run_tick(settle_value);

  recording = true;
  record_start_s = phaser.time_s();
  const long fallback_ticks_before = loop ? loop->ticks() : 0;
  const bool fallback_before = loop && loop->fallback_active();
  for (long k = 0; k < n; ++k) {
    result.record.r(k) = schedule(k);
    result.true_phase_deg(k) = phaser.phase_deg();
    result.record.u(k) = run_tick(schedule(k));
  }
  if (open_loop) result.record.r.setZero();  // no reference in open loop; u holds the schedule

  result.record.y_time =
      Eigen::Map<const Eigen::VectorXd>(y_time.data(), static_cast<Eigen::Index>(y_time.size()));
  result.record.y =
      Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size()));
  result.measurements_on_grid = true;
  for (double t : y_time) {
    const double k = std::round(t / period);
    if (std::abs(t - k * period) > 1e-9) {
      result.measurements_on_grid = false;
      break;
    }
  }
  if (loop && loop->fallback_active()) {
    result.fallback = loop->fallback_reason();
    if (!fallback_before && loop->fallback_tick()) {
      result.fallback_time_s =
          static_cast<double>(*loop->fallback_tick() - fallback_ticks_before) * period;
    } else {
      result.fallback_time_s = 0.0;
    }
  }
  ident::validate(result.record);
  return result;
}

}  // namespace vvt::sim
