#pragma once
// The controller type shared by design, analysis, the simulator and the bench agent.
//
// Sign and units convention (design.md §3): the input is the tracking error e = r - y in deg, the
// output is the actuator command in V RELATIVE to the operating point u0; the absolute command is
// u0 + output, saturated to [limits.u_min, limits.u_max].

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "vvt/lti/state_space.hpp"

namespace vvt::control {

enum class ControllerKind { pi, occ, occ_integrator, occ_dual_input, manual };

std::string_view to_string(ControllerKind kind);
// Throws InvalidArgument listing the valid names.
ControllerKind controller_kind_from_string(std::string_view name);

struct Limits {
  double u_min = 0.0;  // V
  double u_max = 5.0;  // V
};
// Throws InvalidArgument unless u_min < u_max, both finite.
void validate(const Limits& limits);

// One OCC iteration: the weight used and what it achieved.
struct OccIteration {
  Eigen::VectorXd q;  // diagonal of Q (output weights)
  Eigen::MatrixXd y;  // output covariance Y (ny x ny)
  Eigen::MatrixXd u;  // control covariance U (nu x nu)
};

// How the controller was obtained. Fields that do not apply to a kind stay empty (e.g. PI has no
// covariances). All covariances are of the design model (deg^2, V^2 or design-input units).
struct DesignInfo {
  std::string variant;   // "single" | "integrator" | "dual_input" | "pi" | "manual"
  std::string domain;    // "continuous" | "discrete": where the LQG design was made
  std::string method;    // "iteration" | "bracketing" | "fixed_q" | "" (PI/manual)
  std::string verdict;   // "converged" | "inactive_constraint" | "fixed_q" | "given"
  double alpha = 1.0;    // OCC update exponent
  std::string update;    // OCC weight update: "fixed" | "secant" | "" (not an iteration)
  Eigen::MatrixXd r;     // control weight R
  Eigen::MatrixXd wp;    // process-noise intensity Wp
  Eigen::MatrixXd v;     // measurement-noise intensity V
  Eigen::VectorXd ybar;  // output variance bounds (empty with a fixed Q)
  Eigen::VectorXd q;     // final output weights
  Eigen::MatrixXd y;     // achieved output covariance
  Eigen::MatrixXd u;     // achieved control covariance
  double cost = 0.0;     // tr(R U)
  std::vector<OccIteration> iterations;
  std::vector<double> closed_loop_poles_re, closed_loop_poles_im;  // of the design loop
};

struct Controller {
  ControllerKind kind = ControllerKind::manual;
  lti::StateSpace
      continuous;  // ts == 0; may be empty (order 0, no channels) for a discrete-only design
  lti::StateSpace discrete;  // ts == bench period (Tustin of `continuous` or a direct design)
  DesignInfo design;
  Limits limits;

  bool has_continuous() const { return continuous.b.cols() > 0; }
};

// True if the (continuous or discrete) SISO controller has a pole at s = 0 / z = 1, i.e. integral
// action; such controllers need anti-windup.
bool has_integral_action(const lti::StateSpace& controller);

// Checks a controller: SISO, discrete part present with ts > 0, continuous part (if present)
// continuous, valid limits. Throws InvalidArgument naming the problem.
void validate(const Controller& controller);

// Continuous error-form controller -> Tustin at ts; a discrete one at another period goes through
// d2c/c2d Tustin; at the same period it is returned unchanged.
lti::StateSpace controller_at_period(const lti::StateSpace& controller, double ts);

}  // namespace vvt::control
