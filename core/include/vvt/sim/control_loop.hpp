#pragma once
// The real-time control loop tick shared by the simulator and the bench agent:
//   latest held cam-phase measurement -> controller (control::ControllerExecutor: saturation to the
//   limits, anti-windup, operating-point offset u0) -> actuator command (V),
// with bumpless switching between controllers and a guard that falls back to the baseline PI of
// the paper (Eq. 26: Kp 0.2 V/deg, Ki 0.1 V/(deg s)) if the active controller's output is not
// finite or stays saturated longer than a limit, or if the measurement is bad (not finite, outside
// the travel, or stale). tick() allocates nothing and throws nothing.

#include <limits>
#include <optional>
#include <string_view>

#include "vvt/control/controller.hpp"
#include "vvt/control/controller_executor.hpp"

namespace vvt::sim {

enum class FallbackReason {
  none,
  non_finite_output,
  saturated_too_long,
  measurement_non_finite,
  measurement_out_of_range,
  measurement_stale,
};
std::string_view to_string(FallbackReason reason);

struct ControlLoopOptions {
  double period_s = 0.005;          // control tick (s)
  double u0 = 2.5;                  // operating-point offset (V)
  control::Limits limits;           // 0 ... 5 V
  double saturation_limit_s = 3.0;  // continuous saturation tolerated before the fallback (s)
  double baseline_kp = 0.2;         // Eq. 26
  double baseline_ki = 0.1;         // Eq. 26
  // Measurement guard: a held measurement outside [min, max] or older than stale_limit_s (0: not
  // checked) is a fault. While it lasts the PI runs on the last good measurement.
  double measurement_min_deg = -std::numeric_limits<double>::infinity();
  double measurement_max_deg = std::numeric_limits<double>::infinity();
  double stale_limit_s = 0.0;
};

class ControlLoop {
 public:
  // Builds the executor of `controller` (its discrete part must have ts == options.period_s) and
  // the baseline PI. Throws InvalidArgument on bad options or controller.
  ControlLoop(const control::Controller& controller, const ControlLoopOptions& options = {});
  ControlLoop(const lti::StateSpace& discrete_controller, const ControlLoopOptions& options = {});

  // One tick: reference (deg), the latest held measurement (deg) and its age in ticks (0: it
  // arrived during the last tick) -> command (V).
  double tick(double reference_deg, double measured_deg, long measurement_age_ticks);
  double tick(double reference_deg, double measured_deg) {
    return tick(reference_deg, measured_deg, 0);
  }

  // Replaces the active controller; the new one starts from the current command (bumpless when it
  // has integral action). Clears a fallback. Allocates (call outside the tick).
  void switch_controller(const control::Controller& controller);
  void switch_controller(const lti::StateSpace& discrete_controller);

  // Starts the active controller from this absolute command (bumpless initialisation).
  void initialize(double command_v);

  double last_command() const { return last_command_; }
  bool fallback_active() const { return fallback_reason_ != FallbackReason::none; }
  FallbackReason fallback_reason() const { return fallback_reason_; }
  // Tick index (since construction) at which the fallback engaged.
  std::optional<long> fallback_tick() const { return fallback_tick_; }
  long ticks() const { return tick_count_; }
  // The measurement fault of the last tick (none if the measurement was good).
  FallbackReason measurement_fault() const { return measurement_fault_; }
  const ControlLoopOptions& options() const { return options_; }

 private:
  void engage_fallback(FallbackReason reason, double command_v);

  ControlLoopOptions options_;
  std::optional<control::ControllerExecutor> active_;
  control::ControllerExecutor baseline_;
  bool using_baseline_ = false;
  long saturation_ticks_limit_ = 0;
  long saturated_ticks_ = 0;
  long stale_ticks_limit_ = 0;  // 0: not checked
  double last_good_measurement_ = std::numeric_limits<double>::quiet_NaN();
  FallbackReason measurement_fault_ = FallbackReason::none;
  long tick_count_ = 0;
  double last_command_ = 0.0;
  FallbackReason fallback_reason_ = FallbackReason::none;
  std::optional<long> fallback_tick_;
};

}  // namespace vvt::sim
