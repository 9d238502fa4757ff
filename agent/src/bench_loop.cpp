#include "bench_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vvt/control/pi_controller.hpp"
#include "vvt/error.hpp"

namespace vvt::agent {

namespace aa = api::agent;

BenchLoop::BenchLoop(Driver& driver, const BenchLoopOptions& options)
    : driver_(driver), options_(options) {
  if (options_.batch_ticks < 1 || options_.batch_ticks > static_cast<long>(aa::kMaxBatchTicks)) {
    throw InvalidArgument("bench loop: batch_ticks must be within 1..4096");
  }
  if (!(options_.stale_periods > 0.0)) throw InvalidArgument("bench loop: stale_periods > 0");
  bench_loop_ = make_loop(control::pi_controller(0.2, 0.1, options_.period_s).discrete, options_.u0,
                          control::Limits{});
  last_command_ = std::clamp(options_.u0, 0.0, 5.0);
  reference_ = options_.idle_reference_deg;
  measurements_.reserve(64);
  telemetry_.dt_s = options_.period_s;
}

std::unique_ptr<sim::ControlLoop> BenchLoop::make_loop(const lti::StateSpace& controller, double u0,
                                                       const control::Limits& limits) const {
  sim::ControlLoopOptions o;
  o.period_s = options_.period_s;
  o.u0 = u0;
  o.limits = limits;
  o.saturation_limit_s = options_.saturation_limit_s;
  o.measurement_min_deg = driver_.measurement_min_deg();
  o.measurement_max_deg = driver_.measurement_max_deg();
  // 4 cam events per engine cycle of 120/rpm s.
  o.stale_limit_s = options_.stale_periods * 30.0 / driver_.operating_point().rpm;
  return std::make_unique<sim::ControlLoop>(controller, o);
}

bool BenchLoop::fallback_active() const {
  if (experiment_ && experiment_->loop) return experiment_->loop->fallback_active();
  return bench_loop_->fallback_active();
}

BenchLoop::PreparedPlan BenchLoop::prepare(const sim::ExperimentPlan& plan, double period_s) {
  sim::validate(plan);
  return PreparedPlan{plan, sim::plan_schedule(plan, period_s), period_s};
}

std::optional<std::string> BenchLoop::start_experiment(std::int64_t experiment_id,
                                                       const sim::ExperimentPlan& plan,
                                                       std::optional<std::uint64_t> seed) {
  if (experiment_) return start_experiment(experiment_id, PreparedPlan{}, seed);  // refused
  try {
    return start_experiment(experiment_id, prepare(plan, options_.period_s), seed);
  } catch (const std::exception& ex) {
    return std::string("plan refused: ") + ex.what();
  }
}

std::optional<std::string> BenchLoop::start_experiment(std::int64_t experiment_id,
                                                       PreparedPlan prepared,
                                                       std::optional<std::uint64_t> seed) {
  if (experiment_) {
    return "experiment " + std::to_string(experiment_->id) + " is running on this bench";
  }
  if (prepared.period_s != options_.period_s) {
    return "plan refused: prepared for a " + std::to_string(prepared.period_s) +
           " s period, the loop runs at " + std::to_string(options_.period_s) + " s";
  }
  const sim::ExperimentPlan& plan = prepared.plan;
  // Live ticks so far go out before the bench clock may restart (one frame, one clock).
  flush_telemetry();
  const bool restarted = seed && driver_.restart(*seed);
  if (restarted) {
    // From rest, as sim::run_experiment starts: the sensor reads the quantised phase 0 until the
    // first cam event, and the command is the operating point's.
    have_measurement_ = true;
    held_ = 0.0;
    age_ = 0;
    last_command_ = std::clamp(plan.u0, 0.0, 5.0);
  }
  Experiment e;
  try {
    e.open_loop = std::holds_alternative<sim::OpenLoopPlan>(plan.kind);
    if (const auto* p = std::get_if<sim::PrbsIdPlan>(&plan.kind)) {
      e.loop =
          make_loop(lti::static_gain(Eigen::MatrixXd::Constant(1, 1, p->kp), options_.period_s),
                    plan.u0, control::Limits{});
    } else if (const auto* s = std::get_if<sim::StepTestPlan>(&plan.kind)) {
      e.loop = make_loop(s->controller.discrete, plan.u0, s->controller.limits);
      if (!restarted) e.loop->initialize(last_command_);  // bumpless where it integrates
    }
  } catch (const std::exception& ex) {
    return std::string("plan refused: ") + ex.what();
  }
  e.schedule = std::move(prepared.schedule);
  e.id = experiment_id;
  e.settle_ticks = std::lround(sim::settle_duration_s(plan) / options_.period_s);
  e.settle_value = sim::settle_reference(plan);
  e.plan = std::move(prepared.plan);
  e.k = e.settle_ticks > 0 ? -1 : 0;
  e.batch.experiment_id = experiment_id;
  e.batch.r.reserve(static_cast<std::size_t>(options_.batch_ticks));
  e.batch.u.reserve(static_cast<std::size_t>(options_.batch_ticks));
  if (e.k == 0) e.record_start_s = driver_.time_s();
  experiment_ = std::move(e);
  experiment_fallback_reported_.reset();
  return std::nullopt;
}

void BenchLoop::stop(std::optional<std::int64_t> experiment_id) {
  if (!experiment_) return;
  if (experiment_id && *experiment_id != experiment_->id) return;
  finish_experiment("stopped", "stopped by the server");
}

void BenchLoop::deploy(std::int64_t deployment_id, std::int64_t version,
                       const control::Controller& controller) {
  aa::ControllerAck ack;
  ack.deployment_id = deployment_id;
  ack.version = version;
  try {
    if (!controller.discrete.a.allFinite() || !controller.discrete.b.allFinite() ||
        !controller.discrete.c.allFinite() || !controller.discrete.d.allFinite()) {
      throw InvalidArgument("the controller's matrices are not finite");
    }
    auto loop = make_loop(controller.discrete, options_.u0, controller.limits);
    loop->initialize(last_command_);
    bench_loop_ = std::move(loop);
    bench_fallback_reported_.reset();
    version_ = version;
    ack.accepted = true;
  } catch (const std::exception& ex) {
    ack.accepted = false;
    ack.reason = ex.what();
  }
  outbox_.emplace_back(std::move(ack));
}

std::optional<std::string> BenchLoop::set_operating_point(const sim::OperatingPoint& op) {
  if (!driver_.can_set_operating_point()) {
    return "the " + std::string(driver_.name()) + " driver cannot set the operating point";
  }
  try {
    sim::validate(op);
  } catch (const std::exception& ex) {
    return ex.what();
  }
  driver_.set_operating_point(op);
  return std::nullopt;
}

void BenchLoop::report_fallback(const sim::ControlLoop& loop, std::optional<long>& reported) {
  if (!loop.fallback_active() || reported == loop.fallback_tick()) return;
  reported = loop.fallback_tick();
  aa::Fault f;
  f.reason = std::string(sim::to_string(loop.fallback_reason()));
  f.tick = tick_;
  if (experiment_) f.experiment_id = experiment_->id;
  f.controller_version = version_;
  outbox_.emplace_back(std::move(f));
}

void BenchLoop::flush_telemetry() {
  if (telemetry_.r.empty()) return;
  outbox_.emplace_back(std::move(telemetry_));
  telemetry_ = aa::Telemetry{};
  telemetry_.dt_s = options_.period_s;
}

void BenchLoop::tick() {
  if (experiment_) {
    if (auto why = driver_.exhausted()) finish_experiment("stopped", *why);
  }
  double value = reference_;
  double command = 0.0;
  bool recording = false;
  if (experiment_) {
    Experiment& e = *experiment_;
    recording = e.k >= 0;
    value = recording ? e.schedule(e.k) : e.settle_value;
    if (e.open_loop) {
      command = std::clamp(value, 0.0, 5.0);
    } else if (!have_measurement_) {
      command = last_command_;
    } else {
      command = e.loop->tick(value, held_, age_);
      report_fallback(*e.loop, experiment_fallback_reported_);
    }
    if (recording) {
      const double r = e.open_loop ? 0.0 : value;
      if (e.batch.r.empty()) e.batch.first_tick = e.k;
      e.batch.r.push_back(r);
      e.batch.u.push_back(command);
      e.checksum.add_tick(r, command);
    }
  } else if (have_measurement_) {
    command = bench_loop_->tick(reference_, held_, age_);
    report_fallback(*bench_loop_, bench_fallback_reported_);
  } else {
    command = last_command_;  // no measurement yet: hold the operating-point command
  }
  last_command_ = command;
  // A live frame never mixes experiments, or settling and recording, so that a subscriber can
  // tell an experiment's recorded ticks (and their index) from the rest.
  std::optional<std::int64_t> live_experiment, live_tick;
  if (experiment_) live_experiment = experiment_->id;
  if (recording) live_tick = experiment_->k;
  if (!telemetry_.r.empty() && (telemetry_.experiment_id != live_experiment ||
                                telemetry_.first_tick.has_value() != live_tick.has_value())) {
    flush_telemetry();
  }
  if (telemetry_.r.empty()) {
    telemetry_.experiment_id = live_experiment;
    telemetry_.first_tick = live_tick;
    telemetry_.t0_s = driver_.time_s();
    const auto n = static_cast<std::size_t>(options_.telemetry_ticks);
    telemetry_.r.reserve(n);
    telemetry_.u.reserve(n);
    telemetry_.y.reserve(n);
  }
  telemetry_.r.push_back(value);
  telemetry_.u.push_back(command);
  telemetry_.y.push_back(have_measurement_ ? held_ : std::numeric_limits<double>::quiet_NaN());
  if (static_cast<long>(telemetry_.r.size()) >= options_.telemetry_ticks) flush_telemetry();

  measurements_.clear();
  driver_.tick(command, measurements_);
  ++tick_;
  if (measurements_.empty()) {
    ++age_;
  } else {
    age_ = 0;
    have_measurement_ = true;
    held_ = measurements_.back().phase_deg;
  }
  if (!experiment_) return;

  Experiment& e = *experiment_;
  const long n = e.schedule.size();
  if (recording) {
    for (const auto& m : measurements_) {
      const double t = m.time_s - e.record_start_s;
      if (t >= 0.0 && t < static_cast<double>(n) * options_.period_s && t > e.last_y_time) {
        e.batch.y_time.push_back(t);
        e.batch.y.push_back(m.phase_deg);
        e.checksum.add_measurement(t, m.phase_deg);
        e.last_y_time = t;
        ++e.measurements;
      }
    }
    ++e.k;
    if (static_cast<long>(e.batch.r.size()) >= options_.batch_ticks) flush_batch(e);
    if (e.loop && e.loop->fallback_active()) {
      return finish_experiment("failed",
                               "the controller fell back to the baseline PI (" +
                                   std::string(sim::to_string(e.loop->fallback_reason())) + ")");
    }
    if (e.k >= n) finish_experiment("complete", "");
  } else if (++e.settled >= e.settle_ticks) {
    e.k = 0;
    e.record_start_s = driver_.time_s();
  }
}

void BenchLoop::flush_batch(Experiment& e) {
  if (e.batch.r.empty()) return;
  aa::Samples out;
  out.experiment_id = e.id;
  out.first_tick = e.batch.first_tick;
  out.r.swap(e.batch.r);
  out.u.swap(e.batch.u);
  out.y_time.swap(e.batch.y_time);
  out.y.swap(e.batch.y);
  outbox_.emplace_back(std::move(out));
  e.batch.r.reserve(static_cast<std::size_t>(options_.batch_ticks));
  e.batch.u.reserve(static_cast<std::size_t>(options_.batch_ticks));
}

void BenchLoop::finish_experiment(const std::string& status, const std::string& reason) {
  Experiment& e = *experiment_;
  flush_batch(e);
  aa::ExperimentDone done;
  done.experiment_id = e.id;
  done.status = status;
  done.reason = reason;
  done.tick_count = std::max(0L, e.k);
  done.measurement_count = e.measurements;
  done.checksum = e.checksum.hex();
  outbox_.emplace_back(std::move(done));
  // The bench controller takes over from the last command; a closed-loop plan ends on its last
  // reference, which the bench controller then holds.
  if (!e.open_loop && e.k > 0) reference_ = e.schedule(std::min<long>(e.k, e.schedule.size()) - 1);
  bench_loop_->initialize(last_command_);
  experiment_.reset();
}

aa::Status BenchLoop::status() const {
  aa::Status s;
  s.operating_point = driver_.operating_point();
  s.controller_version = version_;
  if (experiment_) {
    s.activity = "experiment";
    s.experiment_id = experiment_->id;
    const double total =
        static_cast<double>(experiment_->settle_ticks + experiment_->schedule.size());
    const double done = static_cast<double>(experiment_->settled + std::max(0L, experiment_->k));
    s.progress = total > 0 ? std::clamp(done / total, 0.0, 1.0) : 0.0;
    s.controller =
        experiment_->loop && experiment_->loop->fallback_active() ? "fallback" : "experiment";
  } else {
    s.controller =
        bench_loop_->fallback_active() ? "fallback" : (version_ > 0 ? "deployed" : "baseline");
  }
  return s;
}

}  // namespace vvt::agent
