#include "vvt/sim/control_loop.hpp"

#include <algorithm>
#include <cmath>

#include "vvt/control/pi_controller.hpp"
#include "vvt/error.hpp"

namespace vvt::sim {

namespace {

void validate(const ControlLoopOptions& o) {
  if (!(std::isfinite(o.period_s) && o.period_s > 0.0)) {
    throw InvalidArgument("control loop: period must be > 0 s");
  }
  if (!std::isfinite(o.u0)) throw InvalidArgument("control loop: u0 must be finite");
  control::validate(o.limits);
  if (!(std::isfinite(o.saturation_limit_s) && o.saturation_limit_s > 0.0)) {
    throw InvalidArgument("control loop: saturation limit must be > 0 s");
  }
  if (!(std::isfinite(o.baseline_kp) && std::isfinite(o.baseline_ki))) {
    throw InvalidArgument("control loop: baseline PI gains must be finite");
  }
  if (std::isnan(o.measurement_min_deg) || std::isnan(o.measurement_max_deg) ||
      !(o.measurement_min_deg < o.measurement_max_deg)) {
    throw InvalidArgument("control loop: measurement range must have min < max");
  }
  if (!(std::isfinite(o.stale_limit_s) && o.stale_limit_s >= 0.0)) {
    throw InvalidArgument("control loop: stale limit must be >= 0 s");
  }
}

const ControlLoopOptions& checked(const ControlLoopOptions& o) {
  validate(o);
  return o;
}

void require_period(const lti::StateSpace& k, double period_s) {
  if (!(k.ts > 0.0) || std::abs(k.ts - period_s) > 1e-9 * period_s) {
    throw InvalidArgument("control loop: the controller's sample time (" + std::to_string(k.ts) +
                          " s) differs from the control period (" + std::to_string(period_s) +
                          " s)");
  }
}

}  // namespace

std::string_view to_string(FallbackReason reason) {
  switch (reason) {
    case FallbackReason::none:
      return "none";
    case FallbackReason::non_finite_output:
      return "non_finite_output";
    case FallbackReason::saturated_too_long:
      return "saturated_too_long";
    case FallbackReason::measurement_non_finite:
      return "measurement_non_finite";
    case FallbackReason::measurement_out_of_range:
      return "measurement_out_of_range";
    case FallbackReason::measurement_stale:
      return "measurement_stale";
  }
  return "none";
}

ControlLoop::ControlLoop(const lti::StateSpace& discrete_controller,
                         const ControlLoopOptions& options)
    : options_(checked(options)),
      baseline_(control::pi_controller(options.baseline_kp, options.baseline_ki, options.period_s,
                                       options.limits),
                options.u0) {
  require_period(discrete_controller, options_.period_s);
  active_.emplace(discrete_controller, options_.limits, options_.u0);
  saturation_ticks_limit_ =
      std::max(1L, std::lround(options_.saturation_limit_s / options_.period_s));
  if (options_.stale_limit_s > 0.0) {
    stale_ticks_limit_ = std::max(1L, std::lround(options_.stale_limit_s / options_.period_s));
  }
  last_command_ = std::clamp(options_.u0, options_.limits.u_min, options_.limits.u_max);
}

ControlLoop::ControlLoop(const control::Controller& controller, const ControlLoopOptions& options)
    : ControlLoop(controller.discrete, options) {}

void ControlLoop::initialize(double command_v) {
  if (!std::isfinite(command_v)) throw InvalidArgument("control loop: initial command not finite");
  last_command_ = std::clamp(command_v, options_.limits.u_min, options_.limits.u_max);
  if (using_baseline_) {
    baseline_.initialize_bumpless(last_command_);
  } else {
    active_->initialize_bumpless(last_command_);
  }
}

void ControlLoop::switch_controller(const lti::StateSpace& discrete_controller) {
  require_period(discrete_controller, options_.period_s);
  active_.emplace(discrete_controller, options_.limits, options_.u0);
  active_->initialize_bumpless(last_command_);
  using_baseline_ = false;
  saturated_ticks_ = 0;
  fallback_reason_ = FallbackReason::none;
  fallback_tick_.reset();
}

void ControlLoop::switch_controller(const control::Controller& controller) {
  switch_controller(controller.discrete);
}

void ControlLoop::engage_fallback(FallbackReason reason, double command_v) {
  using_baseline_ = true;
  fallback_reason_ = reason;
  fallback_tick_ = tick_count_;
  saturated_ticks_ = 0;
  baseline_.initialize_bumpless(command_v);
}

double ControlLoop::tick(double reference_deg, double measured_deg, long measurement_age_ticks) {
  measurement_fault_ = FallbackReason::none;
  if (!std::isfinite(measured_deg)) {
    measurement_fault_ = FallbackReason::measurement_non_finite;
  } else if (measured_deg < options_.measurement_min_deg ||
             measured_deg > options_.measurement_max_deg) {
    measurement_fault_ = FallbackReason::measurement_out_of_range;
  } else if (stale_ticks_limit_ > 0 && measurement_age_ticks > stale_ticks_limit_) {
    measurement_fault_ = FallbackReason::measurement_stale;
  } else {
    last_good_measurement_ = measured_deg;
  }
  if (measurement_fault_ != FallbackReason::none) {
    if (!using_baseline_) engage_fallback(measurement_fault_, last_command_);
    // The PI holds on the last good measurement (none yet: zero error, the command stays).
    measured_deg = std::isfinite(last_good_measurement_) ? last_good_measurement_ : reference_deg;
  }
  const double error = reference_deg - measured_deg;
  double command = 0.0;
  if (using_baseline_) {
    command = baseline_.step(error);
  } else {
    command = active_->step(error);
    if (!std::isfinite(active_->last_unsaturated()) || !std::isfinite(command)) {
      // Start the PI from the last good command; this tick already uses it.
      engage_fallback(FallbackReason::non_finite_output, last_command_);
      command = baseline_.step(error);
    } else if (active_->saturated()) {
      if (++saturated_ticks_ > saturation_ticks_limit_) {
        engage_fallback(FallbackReason::saturated_too_long, command);
        command = baseline_.step(error);
      }
    } else {
      saturated_ticks_ = 0;
    }
  }
  if (!std::isfinite(command)) command = last_command_;  // never hand a NaN to the actuator
  last_command_ = command;
  ++tick_count_;
  return command;
}

}  // namespace vvt::sim
