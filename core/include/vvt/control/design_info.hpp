#pragma once
// How a controller was obtained: the record of its design kept with the Controller, serialised as
// the "design" object of the wire format (its enums as the strings of to_string).

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

namespace vvt::control {

// How the OCC weight update picks its exponent (see occ.hpp).
enum class OccUpdate { fixed, secant };
std::string_view to_string(OccUpdate update);
OccUpdate occ_update_from_string(
    std::string_view name);  // "fixed" | "secant"; else InvalidArgument

// How the output weights were found: the paper's iteration, the single-constraint bracketing
// solve, or a weight given by the user.
enum class DesignMethod { iteration, bracketing, fixed_q };
std::string_view to_string(DesignMethod method);
DesignMethod design_method_from_string(std::string_view name);  // InvalidArgument listing names

// What the design achieved.
//  converged:           every bound is met with equality (active constraints).
//  inactive_constraint: some bound is met with zero weight: no control is needed on that output at
//                       that bound (with one output, the design is the zero controller).
//  fixed_q:             the user fixed the weight; no bound was imposed.
//  given:               not designed here (PI baseline, manual controller).
enum class DesignVerdict { converged, inactive_constraint, fixed_q, given };
std::string_view to_string(DesignVerdict verdict);
DesignVerdict design_verdict_from_string(std::string_view name);  // InvalidArgument listing names
// One sentence for a user: what the verdict means for the controller.
std::string_view describe(DesignVerdict verdict);

// One OCC iteration: the weight used and what it achieved.
struct OccIteration {
  Eigen::VectorXd q;  // diagonal of Q (output weights)
  Eigen::MatrixXd y;  // output covariance Y (ny x ny)
  Eigen::MatrixXd u;  // control covariance U (nu x nu)
};

// The accuracy of the final LQG design, as checked by its driver (lqg.hpp): relative residuals of
// the control and filter Riccati equations and of the closed-loop covariance equation, and the
// Riccati condition estimates (forward error is at most about condition x residual).
struct LqgDiagnostics {
  double control_residual = 0.0;
  double filter_residual = 0.0;
  double covariance_residual = 0.0;
  double control_condition = 0.0;
  double filter_condition = 0.0;
};

// Fields that do not apply to a kind stay empty (e.g. PI has no covariances). All covariances are
// of the design model (deg^2, V^2 or design-input units).
struct DesignInfo {
  std::string variant;                 // "single" | "integrator" | "dual_input" | "pi" | "manual"
  std::string domain;                  // "continuous" | "discrete": where the LQG design was made
  std::optional<DesignMethod> method;  // none for PI / manual
  DesignVerdict verdict = DesignVerdict::given;
  double alpha = 1.0;               // OCC update exponent
  std::optional<OccUpdate> update;  // none unless an OCC iteration ran
  Eigen::MatrixXd r;                // control weight R
  Eigen::MatrixXd wp;               // process-noise intensity Wp
  Eigen::MatrixXd v;                // measurement-noise intensity V
  Eigen::VectorXd ybar;             // output variance bounds (empty with a fixed Q)
  Eigen::VectorXd q;                // final output weights
  Eigen::MatrixXd y;                // achieved output covariance
  Eigen::MatrixXd u;                // achieved control covariance
  double cost = 0.0;                // tr(R U)
  std::vector<OccIteration> iterations;
  std::vector<double> closed_loop_poles_re, closed_loop_poles_im;  // of the design loop
  std::optional<LqgDiagnostics> diagnostics;                       // LQG-based designs
  // Set when a discrete design has no continuous equivalent (why, e.g. a pole at z = -1).
  std::string continuous_absent_reason;
};

}  // namespace vvt::control
