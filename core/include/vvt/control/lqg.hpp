#pragma once
// LQG / H2 design with a strictly proper controller (algorithms.md §5.1-5.3).
//
// Plant (continuous, ts == 0):  x' = A x + B u + Dp w,  y = Cy x,  z = M x + Du u + v
// Plant (discrete,   ts  > 0):  x+ = A x + B u + Dp w,  same outputs,  E ww' = Wp, E vv' = V
// Controller (raw LQG sign):    xc' = Ac xc + F z,  u = G xc
//   continuous: CARE for K (weight Cy' Q Cy, R), G = -R^-1 B'K; filter CARE for P, F = P M' V^-1
//   discrete (one-step predictor): DAREs, G = -(R + B'KB)^-1 B'KA, F = A P M' (V + M P M')^-1
//   Ac = A + B G - F M - F Du G (the observer uses z - Du u).
// Closed-loop covariance X~ of [x; xc] by the §5.3 shortcut (estimate and error are uncorrelated
// for the optimal filter / one-step predictor): X^ from the n x n Lyapunov / Stein equation of
// A + B G, X~ = [[X^ + P, X^], [X^, X^]]; its residual is that of the full 2n x 2n equation.
// Y = Cy X11 Cy', U = G X22 G'. (Y ignores Du: the performance output is Cy x.) Closed-loop poles
// by separation: eig(A + B G) and eig(A - F M).
// The error-form controller (e = r - z -> u) is (Ac, F, -G, 0).

#include <Eigen/Dense>

#include "vvt/control/design_info.hpp"
#include "vvt/linalg/lyapunov.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::control {

struct LqgPlant {
  Eigen::MatrixXd a, b;  // n x n, n x nu
  Eigen::MatrixXd cy;    // performance outputs, ny x n
  Eigen::MatrixXd m;     // measurements, nz x n
  Eigen::MatrixXd dp;    // process-noise input, n x nw
  Eigen::MatrixXd du;    // measurement feedthrough, nz x nu (empty = 0)
  double ts = 0.0;       // 0: continuous
};

struct LqgWeights {
  Eigen::MatrixXd q;   // ny x ny, on Cy (PSD)
  Eigen::MatrixXd r;   // nu x nu (PD)
  Eigen::MatrixXd wp;  // nw x nw process-noise intensity / covariance (PSD)
  Eigen::MatrixXd v;   // nz x nz measurement-noise intensity / covariance (PD)
};

struct LqgDesign {
  Eigen::MatrixXd ac, f, g;                // controller (raw LQG sign)
  Eigen::MatrixXd k, p;                    // control and filter Riccati solutions
  Eigen::MatrixXd closed_loop_a;           // [[A, B G], [F M, Ac + F Du G]]
  Eigen::MatrixXd closed_loop_covariance;  // X~ (2n x 2n)
  Eigen::MatrixXd y, u;                    // output and control covariances
  double cost = 0.0;                       // tr(R U)
  Eigen::VectorXcd closed_loop_poles;
  // Relative residuals of the control / filter Riccati equations and of the closed-loop
  // covariance equation, and the Riccati condition estimates (riccati.hpp).
  double control_residual = 0.0, filter_residual = 0.0, covariance_residual = 0.0;
  double control_condition = 0.0, filter_condition = 0.0;
  double ts = 0.0;

  LqgDiagnostics diagnostics() const {
    return {control_residual, filter_residual, covariance_residual, control_condition,
            filter_condition};
  }

  // (Ac, F, -G, 0) at ts: maps the error e = r - z to u.
  lti::StateSpace error_form_controller() const;
};

// The driver's acceptance thresholds on its kernels' residuals (all relative backward errors; a
// good solve gives ~1e-15). Above them the "solution" does not satisfy its equation to half the
// digits of a double (sqrt(eps) ~ 1.5e-8), and the design throws InaccurateSolution instead of
// returning it: typically a nearly unstabilisable plant or a very cheap control weight.
inline constexpr double kRiccatiResidualLimit = 1e-8;
inline constexpr double kCovarianceResidualLimit = linalg::kLyapunovResidualLimit;

// Throws InvalidArgument on shape errors, NumericalError with the reason (phrased for the design:
// "(A, B) not stabilisable", "(A, M) not detectable", ...) when a Riccati equation has no
// stabilising solution, InaccurateSolution when a residual is above its limit.
LqgDesign design_lqg(const LqgPlant& plant, const LqgWeights& weights);

// The filter half of the design; it does not depend on Q, so a sequence of designs on the same
// plant and noise (the OCC iteration) solves it once.
struct LqgFilter {
  Eigen::MatrixXd p, f;    // filter Riccati solution and gain
  Eigen::VectorXcd poles;  // eig(A - F M)
  double residual = 0.0;
  double condition = 0.0;
};
LqgFilter design_lqg_filter(const LqgPlant& plant, const LqgWeights& weights);

// design_lqg with the filter given and the control Riccati equation warm-started from the gain
// `warm_gain` (= -G of a neighbouring design; empty: cold solve). Same result as design_lqg to
// rounding; the control residual reported is that of the returned solution.
LqgDesign design_lqg(const LqgPlant& plant, const LqgWeights& weights, const LqgFilter& filter,
                     const Eigen::MatrixXd& warm_gain);

void validate(const LqgPlant& plant);

}  // namespace vvt::control
