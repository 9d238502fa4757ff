#include "vvt/control/lqg.hpp"

#include <cmath>
#include <string>

#include "vvt/error.hpp"
#include "vvt/linalg/lyapunov.hpp"
#include "vvt/linalg/riccati.hpp"

namespace vvt::control {

namespace {

using Eigen::MatrixXd;

std::string shape(const MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

void require(const MatrixXd& m, Eigen::Index rows, Eigen::Index cols, const char* name) {
  if (m.rows() != rows || m.cols() != cols) {
    throw InvalidArgument(std::string("LQG: ") + name + " must be " + std::to_string(rows) + "x" +
                          std::to_string(cols) + ", got " + shape(m));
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

LqgDesign design_lqg(const LqgPlant& plant, const LqgWeights& w) {
  validate(plant);
  const Eigen::Index n = plant.a.rows(), nu = plant.b.cols(), ny = plant.cy.rows(),
                     nz = plant.m.rows(), nw = plant.dp.cols();
  require(w.q, ny, ny, "Q");
  require(w.r, nu, nu, "R");
  require(w.wp, nw, nw, "Wp");
  require(w.v, nz, nz, "V");
  const bool discrete = plant.ts > 0.0;
  const MatrixXd& a = plant.a;
  const MatrixXd& b = plant.b;
  const MatrixXd& mm = plant.m;
  const MatrixXd du = plant.du.size() > 0 ? plant.du : MatrixXd::Zero(nz, nu);
  const MatrixXd state_weight = plant.cy.transpose() * w.q * plant.cy;
  const MatrixXd process = plant.dp * w.wp * plant.dp.transpose();

  LqgDesign d;
  d.ts = plant.ts;
  linalg::RiccatiSolution control, filter;
  try {
    control = discrete ? linalg::solve_dare(a, b, state_weight, w.r)
                       : linalg::solve_care(a, b, state_weight, w.r);
  } catch (const linalg::RiccatiError& e) {
    rethrow_design(e, false);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("LQG control weights: ") + e.what());
  }
  try {
    filter = discrete ? linalg::solve_dare(a.transpose(), mm.transpose(), process, w.v)
                      : linalg::solve_care(a.transpose(), mm.transpose(), process, w.v);
  } catch (const linalg::RiccatiError& e) {
    rethrow_design(e, true);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("LQG noise intensities: ") + e.what());
  }
  d.k = control.x;
  d.p = filter.x;
  d.g = -control.gain;            // u = G x^
  d.f = filter.gain.transpose();  // continuous: P M' V^-1; discrete: A P M' (V + M P M')^-1
  d.control_residual = control.residual;
  d.filter_residual = filter.residual;
  d.ac = a + b * d.g - d.f * mm - d.f * du * d.g;

  // Closed loop on [x; xc]: the feedthrough terms cancel (observer subtracts Du u).
  d.closed_loop_a.resize(2 * n, 2 * n);
  d.closed_loop_a << a, b * d.g, d.f * mm, d.ac + d.f * du * d.g;
  MatrixXd noise = MatrixXd::Zero(2 * n, 2 * n);
  noise.topLeftCorner(n, n) = process;
  noise.bottomRightCorner(n, n) = d.f * w.v * d.f.transpose();
  const linalg::LyapunovSolution cov =
      discrete ? linalg::solve_discrete_lyapunov(d.closed_loop_a, noise)
               : linalg::solve_continuous_lyapunov(d.closed_loop_a, noise);
  d.closed_loop_covariance = cov.x;
  d.covariance_residual = cov.residual;
  d.y = plant.cy * cov.x.topLeftCorner(n, n) * plant.cy.transpose();
  d.u = d.g * cov.x.bottomRightCorner(n, n) * d.g.transpose();
  d.cost = (w.r * d.u).trace();
  d.closed_loop_poles = d.closed_loop_a.eigenvalues();
  if (!d.y.allFinite() || !d.u.allFinite())
    throw NumericalError("LQG: closed-loop covariance is not finite");
  return d;
}

}  // namespace vvt::control
