#pragma once
// Closed-loop analysis of a (plant, controller) pair in the unity-feedback loop
//   e = r - y,  u = K e,  y = G u.
// Both continuous, or both discrete with the same period. Plus the sampled loop as it runs on a
// bench: the discrete controller in a ControllerExecutor every tick, the plant ZOH-discretised at
// the tick, the cam phase measured every `ratio` ticks and held in between, quantised, and the
// command saturated around the operating point u0 (with the executor's anti-windup).

#include <limits>
#include <string>

#include <Eigen/Dense>

#include "vvt/control/controller.hpp"
#include "vvt/control/controller_executor.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::control {

struct LoopAnalysis {
  bool stable = false;
  Eigen::VectorXcd closed_loop_poles;
  // Margins of L = K G. Infinity when there is no crossover. gain_margin is the smallest factor > 1
  // that destabilises (1 / |L| at a -180 deg crossing with |L| < 1); lower_gain_margin the largest
  // factor < 1 (crossings with |L| > 1), 0 if none.
  double gain_margin = std::numeric_limits<double>::infinity();
  double gain_margin_db = std::numeric_limits<double>::infinity();
  double phase_crossover_rad_s = std::numeric_limits<double>::quiet_NaN();
  double lower_gain_margin = 0.0;
  double phase_margin_deg = std::numeric_limits<double>::infinity();
  double gain_crossover_rad_s = std::numeric_limits<double>::quiet_NaN();
  double delay_margin_s = std::numeric_limits<double>::infinity();
  // Non-empty when the margins are absent (left infinite / NaN) for a reason other than a loop
  // without crossovers: a loop gain that is numerically zero on the whole grid (the zero
  // controller of an OCC design whose constraint is inactive) has no crossovers to speak of,
  // and a "gain margin" at its phase crossings would only be the reciprocal of rounding noise.
  std::string margins_absent_reason;
};

// Below this |L| on every frequency of the grid (-200 dB), a loop gain counts as zero.
inline constexpr double kNegligibleLoopGain = 1e-10;

// Throws InvalidArgument if the pair does not fit (SISO, same domain / period), NumericalError if
// the loop is not well posed.
LoopAnalysis analyze_loop(const lti::StateSpace& plant, const lti::StateSpace& controller);

// The closed loop r -> [y; u].
lti::StateSpace closed_loop_with_command(const lti::StateSpace& plant,
                                         const lti::StateSpace& controller);

// The loop as it runs on the bench, without limits or quantisation: the discrete controller every
// tick on the measurement taken every `ratio` ticks and held in between (the command's feedthrough
// into y uses the command being applied, as in simulate_sampled_step). That loop is periodic, not
// LTI, so the poles of analyze_loop do not decide its stability: it is stable iff the transition
// of its state over one measurement period (the monodromy matrix) has spectral radius < 1. With
// ratio 1 and a strictly proper plant its eigenvalues are the closed-loop poles of analyze_loop.
struct MultirateStability {
  int ratio = 1;
  double period_s = 0.0;         // ratio * ts, one measurement period
  double spectral_radius = 0.0;  // of the monodromy matrix
  bool stable = false;           // spectral_radius < 1
  Eigen::VectorXcd eigenvalues;  // of the monodromy matrix, largest modulus first
};

// Plant and controller discrete at the same period. Throws InvalidArgument otherwise or for
// ratio < 1, NumericalError if the eigenvalues cannot be computed.
MultirateStability analyze_multirate_loop(const lti::StateSpace& discrete_plant,
                                          const lti::StateSpace& discrete_controller, int ratio);

struct StepSimulation {
  Eigen::VectorXd t, r, y, u;  // u: command (relative to the operating point for the linear loop,
                               // absolute for the sampled loop)
  Eigen::VectorXd y_measured;  // sampled loop: what the controller saw (held, quantised)
};

// Linear loop, no sampling or limits: step of `step` deg at t = 0, samples every dt for duration.
StepSimulation simulate_linear_step(const lti::StateSpace& plant, const lti::StateSpace& controller,
                                    double step, double duration_s, double dt);

struct SampledLoopOptions {
  double step_deg = 20.0;     // reference step (deg) at t_step
  double t_step_s = 0.0;      // time of the step after the start
  double duration_s = 3.0;    // total simulated time
  int ratio = 4;              // controller ticks per measurement (>= 1)
  double quant_deg = 1.0;     // measurement resolution (0: none)
  double y_offset_deg = 0.0;  // absolute output at the operating point (quantisation is absolute)
  double u0 = 2.5;            // operating point (V)
  AntiWindup anti_windup = AntiWindup::automatic;
};

// The controller runs at discrete_controller.ts; the plant is continuous (ZOH at that period) or
// discrete at the same period. Limits come from `limits`. y, r and y_measured are in deviation from
// y_offset; u is absolute. Throws InvalidArgument on incompatible inputs.
StepSimulation simulate_sampled_step(const lti::StateSpace& plant,
                                     const lti::StateSpace& discrete_controller,
                                     const Limits& limits, const SampledLoopOptions& options);

}  // namespace vvt::control
