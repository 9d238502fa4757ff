#pragma once
// Runs a discrete SISO controller on the bench, one call per control tick (5 ms):
//   u_rel = C x + D e,   u = clamp(u0 + u_rel, u_min, u_max),   x+ = A x + B e.
// step() does no allocation and throws nothing; all checks happen in the constructor.
//
// Anti-windup (controllers with integral action, i.e. a pole at z = 1): conditional integration.
// While the output is saturated, the integrator mode's update is skipped when the update would push
// the unsaturated output further beyond the active limit (C (x+ - x) of the same sign as the
// violation) and the error still drives the integral that way; the other modes of the controller
// run on. For a PI controller this is classic integrator clamping. The integrator mode is the
// coordinate w'x / w'v (v, w the right and left null vectors of I - A); if the pole at 1 is not
// simple, the whole state is held instead. Only that mode, and only while the error pushes the
// same way, because holding the whole state of a multi-state controller can lock it at the limit:
// C (A - I) x then keeps its sign whatever the error does.
//
// Observer form (AntiWindup::observer, opt-in): x+ = A x + B e + L (u - u0 - C x - D e) with L the
// Kalman predictor gain of (A, C) with unit weights: the state follows the command actually
// applied, through the stable A - L C, so nothing winds up. It is the linear controller inside the
// limits, but it also bleeds off the integral it needs after a saturated transient (a much slower
// rise), so it is not the default. Falls back to the conditional update if (C, A) is not
// detectable.
//
// Bumpless initialisation: initialize_bumpless(u) sets the state so that, with zero error, the
// output equals the absolute command u now and stays there (an equilibrium x = A x with C x = u -
// u0). That requires integral action; without it, the minimum-norm state with C x = u - u0 is used
// (the output is continuous at the switch but decays afterwards) and false is returned.

#include <Eigen/Dense>

#include "vvt/control/controller.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::control {

enum class AntiWindup {
  automatic,    // conditional update if the controller has integral action, none otherwise
  conditional,  // always use the conditional update
  observer,     // always use the observer form (conditional if (C, A) is not detectable)
  none,         // never (pure linear controller followed by a clamp)
};

class ControllerExecutor {
 public:
  // `discrete_controller`: SISO, ts > 0. `u0`: operating-point offset in V (absolute command at
  // zero controller output). Throws InvalidArgument on a bad controller, limits or u0.
  ControllerExecutor(const lti::StateSpace& discrete_controller, const Limits& limits, double u0,
                     AntiWindup anti_windup = AntiWindup::automatic);
  ControllerExecutor(const Controller& controller, double u0,
                     AntiWindup anti_windup = AntiWindup::automatic);

  // One tick: error e = r - y (deg) -> saturated absolute command (V). A non-finite e returns NaN
  // and leaves the state untouched (the caller's fallback guard decides what to do).
  double step(double error);

  void reset();                                // x = 0
  bool initialize_bumpless(double command_v);  // see above; command is absolute (V)

  double last_command() const { return last_command_; }          // saturated, absolute (V)
  double last_unsaturated() const { return last_unsaturated_; }  // u0 + C x + D e
  bool saturated() const { return saturated_; }
  bool anti_windup_active() const { return anti_windup_; }
  bool observer_anti_windup() const { return observer_; }  // observer form (else conditional)
  bool integral_action() const { return integral_action_; }
  double u0() const { return u0_; }
  double ts() const { return ts_; }
  const Limits& limits() const { return limits_; }
  const Eigen::VectorXd& state() const { return x_; }

 private:
  Eigen::MatrixXd a_;
  Eigen::VectorXd b_, c_;  // b: column, c: row stored as a vector
  double d_ = 0.0;
  double ts_ = 0.0;
  Limits limits_;
  double u0_ = 0.0;
  bool integral_action_ = false;
  bool anti_windup_ = false;
  bool observer_ = false;
  // w / (w'v), v and w the right and left null vectors of I - A: the integrator-mode coordinate
  // of a state (empty if the pole at 1 is not simple).
  Eigen::VectorXd integral_projector_;
  Eigen::VectorXd observer_gain_;  // L of the observer form
  bool has_equilibrium_direction_ = false;
  Eigen::VectorXd equilibrium_direction_;  // x with x = A x and C x = 1 (if integral action)
  Eigen::VectorXd min_norm_direction_;     // x with C x = 1 and minimum norm (if C != 0)
  Eigen::VectorXd x_, x_next_;
  double last_command_ = 0.0;
  double last_unsaturated_ = 0.0;
  bool saturated_ = false;
};

}  // namespace vvt::control
