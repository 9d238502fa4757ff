#include "vvt/control/lqg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "vvt/error.hpp"
#include "vvt/linalg/describe.hpp"
#include "vvt/linalg/lyapunov.hpp"
#include "vvt/linalg/riccati.hpp"

namespace vvt::control {

namespace {

using Eigen::MatrixXd;

void require(const MatrixXd& m, Eigen::Index rows, Eigen::Index cols, const char* name) {
  if (m.rows() != rows || m.cols() != cols) {
    throw InvalidArgument(std::string("LQG: ") + name + " must be " + std::to_string(rows) + "x" +
                          std::to_string(cols) + ", got " + linalg::describe_shape(m));
  }
  if (!m.allFinite())
    throw InvalidArgument(std::string("LQG: ") + name + " has non-finite entries");
}

// Rephrases a Riccati failure in terms of the design problem.
[[noreturn]] void rethrow_design(const linalg::RiccatiError& e, bool filter) {
  using linalg::RiccatiFailure;
  std::string what;
  switch (e.reason()) {
    case RiccatiFailure::r_not_positive_definite:
      what = filter ? "the measurement noise V must be positive definite"
                    : "the control weight R must be positive definite";
      break;
    case RiccatiFailure::not_stabilisable:
      what = filter ? "(A, M) is not detectable" : "(A, B) is not stabilisable";
      break;
    case RiccatiFailure::not_detectable:
      what = filter
                 ? "(A, Dp Wp^1/2) is not stabilisable (a mode is not excited by the process noise)"
                 : "(A, Q^1/2 Cy) is not detectable (a mode is not seen by the weighted output)";
      break;
    case RiccatiFailure::boundary_eigenvalues:
      what = filter ? "a mode on the stability boundary is unobservable or not excited by the noise"
                    : "a mode on the stability boundary is uncontrollable or not weighted";
      break;
    case RiccatiFailure::no_convergence:
      what = "no stabilising Riccati solution";
      break;
  }
  throw NumericalError(std::string("LQG ") + (filter ? "filter" : "control") +
                       " design failed: " + what + " [" + e.what() + "]");
}

// The driver's check of a kernel's diagnostics: a residual above the limit is not a solution.
void require_accurate(const char* equation, double residual, double limit, double condition) {
  if (residual <= limit) return;  // NaN fails too
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "LQG: the %s has relative residual %.3g, above the accepted %.0e (condition "
                "estimate %.3g): the plant is too close to unstabilisable / undetectable, or the "
                "weights are too extreme, for a reliable design",
                equation, residual, limit, condition);
  throw InaccurateSolution(equation, residual, limit, buf);
}

}  // namespace

void validate(const LqgPlant& p) {
  const Eigen::Index n = p.a.rows();
  if (n == 0) throw InvalidArgument("LQG: the plant has no states");
  require(p.a, n, n, "A");
  if (p.b.cols() == 0) throw InvalidArgument("LQG: B has no columns");
  require(p.b, n, p.b.cols(), "B");
  if (p.cy.rows() == 0) throw InvalidArgument("LQG: Cy has no rows");
  require(p.cy, p.cy.rows(), n, "Cy");
  if (p.m.rows() == 0) throw InvalidArgument("LQG: M has no rows");
  require(p.m, p.m.rows(), n, "M");
  if (p.dp.cols() == 0) throw InvalidArgument("LQG: Dp has no columns");
  require(p.dp, n, p.dp.cols(), "Dp");
  if (p.du.size() > 0) require(p.du, p.m.rows(), p.b.cols(), "Du");
  if (!std::isfinite(p.ts) || p.ts < 0.0) throw InvalidArgument("LQG: ts must be >= 0 and finite");
}

lti::StateSpace LqgDesign::error_form_controller() const {
  return lti::StateSpace{ac, f, -g, MatrixXd::Zero(g.rows(), f.cols()), ts};
}

namespace {

void require_weights(const LqgPlant& plant, const LqgWeights& w) {
  require(w.q, plant.cy.rows(), plant.cy.rows(), "Q");
  require(w.r, plant.b.cols(), plant.b.cols(), "R");
  require(w.wp, plant.dp.cols(), plant.dp.cols(), "Wp");
  require(w.v, plant.m.rows(), plant.m.rows(), "V");
}

linalg::RiccatiSolution solve_control(const LqgPlant& plant, const LqgWeights& w,
                                      const MatrixXd& warm_gain) {
  const MatrixXd state_weight = plant.cy.transpose() * w.q * plant.cy;
  linalg::RiccatiSolution control;
  try {
    control = plant.ts > 0.0
                  ? linalg::solve_dare_warm(plant.a, plant.b, state_weight, w.r, warm_gain)
                  : linalg::solve_care_warm(plant.a, plant.b, state_weight, w.r, warm_gain);
  } catch (const linalg::RiccatiError& e) {
    rethrow_design(e, false);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("LQG control weights: ") + e.what());
  }
  require_accurate("control Riccati equation", control.residual, kRiccatiResidualLimit,
                   control.condition_estimate);
  return control;
}

LqgFilter solve_filter(const LqgPlant& plant, const LqgWeights& w) {
  const MatrixXd process = plant.dp * w.wp * plant.dp.transpose();
  linalg::RiccatiSolution filter;
  try {
    filter = plant.ts > 0.0
                 ? linalg::solve_dare(plant.a.transpose(), plant.m.transpose(), process, w.v)
                 : linalg::solve_care(plant.a.transpose(), plant.m.transpose(), process, w.v);
  } catch (const linalg::RiccatiError& e) {
    rethrow_design(e, true);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("LQG noise intensities: ") + e.what());
  }
  LqgFilter out;
  out.p = filter.x;
  out.f = filter.gain.transpose();  // continuous: P M' V^-1; discrete: A P M' (V + M P M')^-1
  out.residual = filter.residual;
  out.condition = filter.condition_estimate;
  require_accurate("filter Riccati equation", out.residual, kRiccatiResidualLimit, out.condition);
  out.poles = filter.closed_loop_eigenvalues;  // eig(A' - M' F') = eig(A - F M)
  return out;
}

LqgDesign assemble(const LqgPlant& plant, const LqgWeights& w, const LqgFilter& filter,
                   const linalg::RiccatiSolution& control) {
  const Eigen::Index n = plant.a.rows(), nu = plant.b.cols(), nz = plant.m.rows();
  const bool discrete = plant.ts > 0.0;
  const MatrixXd& a = plant.a;
  const MatrixXd& b = plant.b;
  const MatrixXd& mm = plant.m;
  const MatrixXd du = plant.du.size() > 0 ? plant.du : MatrixXd::Zero(nz, nu);
  LqgDesign d;
  d.ts = plant.ts;
  d.k = control.x;
  d.p = filter.p;
  d.g = -control.gain;  // u = G x^
  d.f = filter.f;
  d.control_residual = control.residual;
  d.filter_residual = filter.residual;
  d.control_condition = control.condition_estimate;
  d.filter_condition = filter.condition;
  d.ac = a + b * d.g - d.f * mm - d.f * du * d.g;

  // Closed loop on [x; xc]: the feedthrough terms cancel (observer subtracts Du u).
  d.closed_loop_a.resize(2 * n, 2 * n);
  d.closed_loop_a << a, b * d.g, d.f * mm, d.ac + d.f * du * d.g;
  const MatrixXd fvf = d.f * w.v * d.f.transpose();
  // §5.3 shortcut: covariance of the estimate from the n x n equation of A + B G.
  const MatrixXd a_cl = a + b * d.g;
  const MatrixXd estimate_noise =
      discrete ? MatrixXd(d.f * (w.v + mm * d.p * mm.transpose()) * d.f.transpose()) : fvf;
  const linalg::LyapunovSolution est =
      discrete ? linalg::solve_discrete_lyapunov(a_cl, estimate_noise)
               : linalg::solve_continuous_lyapunov(a_cl, estimate_noise);
  MatrixXd& x = d.closed_loop_covariance;
  x.resize(2 * n, 2 * n);
  x << est.x + d.p, est.x, est.x, est.x;
  // Honest residual: of the full closed-loop equation for the assembled X~.
  MatrixXd noise = MatrixXd::Zero(2 * n, 2 * n);
  noise.topLeftCorner(n, n) = plant.dp * w.wp * plant.dp.transpose();
  noise.bottomRightCorner(n, n) = fvf;
  const MatrixXd ax = d.closed_loop_a * x;
  const MatrixXd equation = discrete ? MatrixXd(ax * d.closed_loop_a.transpose() - x + noise)
                                     : MatrixXd(ax + ax.transpose() + noise);
  // Relative to the terms of the equation, like the Riccati residuals.
  const double terms =
      discrete ? (ax * d.closed_loop_a.transpose()).norm() + x.norm() : 2.0 * ax.norm();
  d.covariance_residual = equation.norm() / std::max(terms + noise.norm(), 1e-300);
  require_accurate("closed-loop covariance equation", d.covariance_residual,
                   kCovarianceResidualLimit, est.condition_estimate);
  d.y = plant.cy * x.topLeftCorner(n, n) * plant.cy.transpose();
  d.u = d.g * est.x * d.g.transpose();
  d.cost = (w.r * d.u).trace();
  d.closed_loop_poles.resize(2 * n);
  d.closed_loop_poles << control.closed_loop_eigenvalues, filter.poles;
  if (!d.y.allFinite() || !d.u.allFinite())
    throw NumericalError("LQG: closed-loop covariance is not finite");
  return d;
}

}  // namespace

LqgFilter design_lqg_filter(const LqgPlant& plant, const LqgWeights& w) {
  validate(plant);
  require_weights(plant, w);
  return solve_filter(plant, w);
}

LqgDesign design_lqg(const LqgPlant& plant, const LqgWeights& w) {
  validate(plant);
  require_weights(plant, w);
  // Control first, so that its failure reason is the one reported when both fail.
  const linalg::RiccatiSolution control = solve_control(plant, w, MatrixXd());
  const LqgFilter filter = solve_filter(plant, w);
  return assemble(plant, w, filter, control);
}

LqgDesign design_lqg(const LqgPlant& plant, const LqgWeights& w, const LqgFilter& filter,
                     const MatrixXd& warm_gain) {
  validate(plant);
  require_weights(plant, w);
  const Eigen::Index n = plant.a.rows();
  if (filter.p.rows() != n || filter.p.cols() != n || filter.f.rows() != n ||
      filter.f.cols() != plant.m.rows() || filter.poles.size() != n)
    throw InvalidArgument("LQG: the given filter does not match the plant");
  return assemble(plant, w, filter, solve_control(plant, w, warm_gain));
}

}  // namespace vvt::control
