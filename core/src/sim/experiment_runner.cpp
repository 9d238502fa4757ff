#include "vvt/sim/experiment_runner.hpp"

#include <cmath>
#include <vector>

#include "vvt/error.hpp"
#include "vvt/loop/loop_simulation.hpp"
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

// The simulated phaser as a plant of the loop engine: each control period is a whole number of
// its internal steps; its cam events are the measurements (already quantised and noisy).
class PhaserPlant final : public loop::Plant {
 public:
  PhaserPlant(PhaserModel& phaser, long substeps) : phaser_(phaser), substeps_(substeps) {}
  double time() const override { return phaser_.time_s(); }
  double output() const override { return phaser_.phase_deg(); }
  void measure_at_tick(std::vector<loop::Measurement>&) override {}
  void advance(double command, std::vector<loop::Measurement>& out) override {
    phaser_.set_command(command);
    for (long i = 0; i < substeps_; ++i) {
      if (auto m = phaser_.step()) out.push_back({m->time_s, m->phase_deg, phaser_.phase_deg()});
    }
  }

 private:
  PhaserModel& phaser_;
  long substeps_;
};

// The bench's guarded loop (controller, PI fallback) as a law of the engine.
class GuardedLaw final : public loop::Law {
 public:
  explicit GuardedLaw(ControlLoop& loop) : loop_(loop) {}
  double command(double reference, double held, long age_ticks) override {
    return loop_.tick(reference, held, age_ticks);
  }

 private:
  ControlLoop& loop_;
};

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
  const bool open_loop = std::holds_alternative<OpenLoopPlan>(plan.kind);

  ExperimentResult result;
  result.plan = std::string(plan_name(plan));
  result.operating_point = setup.operating_point;
  result.u0 = plan.u0;
  result.seed = setup.seed;
  if (const auto* p = std::get_if<PrbsIdPlan>(&plan.kind)) result.kp = p->kp;
  result.record.input_period_s = setup.period_s;

  std::optional<ControlLoop> control;
  if (!open_loop) {
    ControlLoopOptions options;
    options.period_s = setup.period_s;
    options.u0 = plan.u0;
    options.saturation_limit_s = setup.saturation_limit_s;
    if (const auto* s = std::get_if<StepTestPlan>(&plan.kind))
      options.limits = s->controller.limits;
    control.emplace(plan_controller(plan, setup.period_s), options);
  }
  PhaserPlant bench(phaser, substeps);
  loop::OpenLoopLaw schedule_law;
  std::optional<GuardedLaw> guarded;
  if (control) guarded.emplace(*control);
  loop::Law& law = guarded ? static_cast<loop::Law&>(*guarded) : schedule_law;

  const double period = setup.period_s;
  const double resolution = setup.parameters.sensor_resolution_deg;
  loop::RunOptions run;
  run.period_s = period;
  run.settle_ticks = std::lround(settle_duration_s(plan) / period);
  run.settle_reference = settle_reference(plan);
  // Held measurement: the sensor reading of the initial phase until the first cam event.
  run.initial_held = resolution * std::floor(setup.initial_phase_deg / resolution + 0.5);
  long fallback_ticks_before = 0;
  bool fallback_before = false;
  run.on_record_start = [&] {
    if (!control) return;
    fallback_ticks_before = control->ticks();
    fallback_before = control->fallback_active();
  };
  const loop::Trace trace = loop::run(bench, law, schedule, run);

  result.record.r = trace.r;
  result.record.u = trace.u;
  result.true_phase_deg = trace.y;
  if (open_loop) result.record.r.setZero();  // no reference in open loop; u holds the schedule
  const auto events = static_cast<Eigen::Index>(trace.measurements.size());
  result.record.y_time.resize(events);
  result.record.y.resize(events);
  for (Eigen::Index j = 0; j < events; ++j) {
    result.record.y_time(j) = trace.measurements[static_cast<std::size_t>(j)].t;
    result.record.y(j) = trace.measurements[static_cast<std::size_t>(j)].measured;
  }
  result.measurements_on_grid = true;
  for (double t : result.record.y_time) {
    const double k = std::round(t / period);
    if (std::abs(t - k * period) > 1e-9) {
      result.measurements_on_grid = false;
      break;
    }
  }
  if (control && control->fallback_active()) {
    result.fallback = control->fallback_reason();
    if (!fallback_before && control->fallback_tick()) {
      result.fallback_time_s =
          static_cast<double>(*control->fallback_tick() - fallback_ticks_before) * period;
    } else {
      result.fallback_time_s = 0.0;
    }
  }
  ident::validate(result.record);
  return result;
}

}  // namespace vvt::sim
