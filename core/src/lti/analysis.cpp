#include "vvt/lti/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "matrix_helpers.hpp"
#include "vvt/error.hpp"
#include "vvt/numeric_constants.hpp"

namespace vvt::lti {

namespace {

// Finite zeros of a SISO system with D = 0 by orthogonal deflation (Emami-Naeini & Van Dooren,
// specialised to one input and one output): rotate the state so that C = [0 ... 0 c]; if the last
// entry of B is zero the zeros are those of the deflated system (A11, B1, c A21), one state less;
// otherwise the zero dynamics are A11 - B1 A21 / b_n. Orthogonal transformations keep it well
// conditioned, and no infinite eigenvalues are ever computed.
Eigen::VectorXcd siso_zeros_strictly_proper(Eigen::MatrixXd a, Eigen::VectorXd b,
                                            Eigen::RowVectorXd c) {
  const double scale_b = b.norm();
  while (a.rows() > 0) {
    const Eigen::Index n = a.rows();
    const double c_norm = c.norm();
    // A transfer function that is zero to working precision has no zeros worth reporting.
    if (c_norm == 0.0 || b.norm() == 0.0) return Eigen::VectorXcd(0);
    // Householder reflection H (symmetric, orthogonal) with c H = [0 ... 0 c_norm].
    Eigen::VectorXd v = c.transpose();
    v(n - 1) -= c_norm;
    Eigen::MatrixXd h = Eigen::MatrixXd::Identity(n, n);
    if (v.norm() > 0.0) h -= 2.0 * v * v.transpose() / v.squaredNorm();
    const Eigen::MatrixXd at = h * a * h;
    const Eigen::VectorXd bt = h * b;
    const double b_last = bt(n - 1);
    const Eigen::MatrixXd a11 = at.topLeftCorner(n - 1, n - 1);
    const Eigen::VectorXd b1 = bt.head(n - 1);
    const Eigen::RowVectorXd a21 = at.row(n - 1).head(n - 1);
    // C A^k B is treated as zero when it is at rounding level relative to ||C|| ||A||^k ||B||.
    if (std::abs(b_last) > 100.0 * kEps * std::max(scale_b, b.norm()) * static_cast<double>(n)) {
      if (n == 1) return Eigen::VectorXcd(0);
      return detail::eigenvalues(a11 - b1 * a21 / b_last);
    }
    a = a11;
    b = b1;
    c = c_norm * a21;
  }
  return Eigen::VectorXcd(0);
}

}  // namespace

Eigen::VectorXcd poles(const StateSpace& sys) {
  validate(sys);
  return detail::eigenvalues(sys.a);
}

Eigen::VectorXcd zeros(const StateSpace& sys) {
  validate(sys);
  const Eigen::Index n = sys.order();
  const Eigen::Index m = sys.inputs();
  if (sys.outputs() != m) {
    throw InvalidArgument("zeros: need a square system (as many outputs as inputs), got " +
                          std::to_string(sys.outputs()) + " outputs and " + std::to_string(m) +
                          " inputs");
  }
  if (n == 0) return Eigen::VectorXcd(0);
  if (sys.is_siso()) {
    const double d = sys.d(0, 0);
    if (d != 0.0) return detail::eigenvalues(sys.a - sys.b * sys.c / d);
    return siso_zeros_strictly_proper(sys.a, sys.b.col(0), sys.c.row(0));
  }
  // Rosenbrock pencil [[A, B], [C, D]] - lambda [[I, 0], [0, 0]]; keep finite eigenvalues.
  Eigen::MatrixXd p(n + m, n + m);
  p << sys.a, sys.b, sys.c, sys.d;
  Eigen::MatrixXd e = Eigen::MatrixXd::Zero(n + m, n + m);
  e.topLeftCorner(n, n).setIdentity();
  Eigen::GeneralizedEigenSolver<Eigen::MatrixXd> solver(p, e, false);
  if (solver.info() != Eigen::Success) throw NumericalError("zeros: QZ iteration did not converge");
  const Eigen::VectorXcd alphas = solver.alphas();
  const Eigen::VectorXd betas = solver.betas();
  const double tol = 1e3 * kEps * std::max(1.0, p.norm());
  std::vector<std::complex<double>> finite;
  for (Eigen::Index i = 0; i < alphas.size(); ++i) {
    if (std::abs(betas(i)) > tol) finite.push_back(alphas(i) / betas(i));
  }
  Eigen::VectorXcd out(static_cast<Eigen::Index>(finite.size()));
  for (Eigen::Index i = 0; i < out.size(); ++i) out(i) = finite[static_cast<size_t>(i)];
  return out;
}

Eigen::MatrixXd dc_gain(const StateSpace& sys) {
  validate(sys);
  const Eigen::Index n = sys.order();
  if (n == 0) return sys.d;
  // Continuous: G(0) = D - C A^-1 B. Discrete: G(1) = D + C (I - A)^-1 B.
  const Eigen::MatrixXd m = sys.is_discrete()
                                ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(n, n) - sys.a)
                                : Eigen::MatrixXd(-sys.a);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(m);
  const double rcond = lu.rcond();
  if (!(rcond > 1e3 * kEps)) {
    throw NumericalError(
        std::string("dc_gain: the system has a pole at ") +
        (sys.is_discrete() ? "z = 1" : "s = 0") +
        " (integrator) to working precision, so its DC gain is infinite (reciprocal condition " +
        std::to_string(rcond) + ")");
  }
  const Eigen::MatrixXd g = sys.d + sys.c * lu.solve(sys.b);
  if (!g.allFinite()) throw NumericalError("dc_gain: result is not finite");
  return g;
}

bool is_stable(const StateSpace& sys) {
  validate(sys);
  if (sys.order() == 0) return true;
  const Eigen::VectorXcd p = detail::eigenvalues(sys.a);
  if (sys.is_discrete()) return p.cwiseAbs().maxCoeff() < 1.0;
  return p.real().maxCoeff() < 0.0;
}

double spectral_bound(const StateSpace& sys) {
  validate(sys);
  if (sys.order() == 0) return sys.is_discrete() ? 0.0 : -std::numeric_limits<double>::infinity();
  const Eigen::VectorXcd p = detail::eigenvalues(sys.a);
  return sys.is_discrete() ? p.cwiseAbs().maxCoeff() : p.real().maxCoeff();
}

Eigen::MatrixXcd frequency_response(const StateSpace& sys, double omega_rad_s) {
  validate(sys);
  if (!std::isfinite(omega_rad_s))
    throw InvalidArgument("frequency_response: frequency must be finite");
  const Eigen::Index n = sys.order();
  const Eigen::MatrixXcd d = sys.d.cast<std::complex<double>>();
  if (n == 0) return d;
  const std::complex<double> point = sys.is_discrete() ? std::polar(1.0, omega_rad_s * sys.ts)
                                                       : std::complex<double>(0.0, omega_rad_s);
  // Solve (point I - A) X = B with a complex LU instead of evaluating polynomials.
  Eigen::MatrixXcd m = -sys.a.cast<std::complex<double>>();
  m.diagonal().array() += point;
  const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(m);
  const double rcond = lu.rcond();
  if (!(rcond > 1e3 * kEps)) {
    throw NumericalError("frequency_response: omega = " + std::to_string(omega_rad_s) +
                         " rad/s is at a pole of the system (reciprocal condition " +
                         std::to_string(rcond) + ")");
  }
  const Eigen::MatrixXcd g =
      d + sys.c.cast<std::complex<double>>() * lu.solve(sys.b.cast<std::complex<double>>());
  if (!g.allFinite()) throw NumericalError("frequency_response: result is not finite");
  return g;
}

std::complex<double> frequency_response_siso(const StateSpace& sys, double omega_rad_s) {
  validate(sys);
  if (!sys.is_siso()) throw InvalidArgument("frequency_response_siso: system is not SISO");
  return frequency_response(sys, omega_rad_s)(0, 0);
}

std::vector<double> log_frequencies_rad(double f_lo_hz, double f_hi_hz, int count) {
  if (!std::isfinite(f_lo_hz) || !std::isfinite(f_hi_hz) || f_lo_hz <= 0.0 || f_hi_hz < f_lo_hz) {
    throw InvalidArgument("log_frequencies_rad: need 0 < f_lo <= f_hi (finite), got " +
                          std::to_string(f_lo_hz) + " and " + std::to_string(f_hi_hz) + " Hz");
  }
  if (count < 1 || (count == 1 && f_hi_hz != f_lo_hz)) {
    throw InvalidArgument("log_frequencies_rad: need count >= 2 (or 1 with f_lo == f_hi), got " +
                          std::to_string(count));
  }
  std::vector<double> w(static_cast<size_t>(count));
  const double lo = std::log(f_lo_hz);
  const double hi = std::log(f_hi_hz);
  for (int i = 0; i < count; ++i) {
    const double t = count == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(count - 1);
    w[static_cast<size_t>(i)] = 2.0 * std::numbers::pi * std::exp(lo + t * (hi - lo));
  }
  // Exact end points, so callers can rely on the inclusive range.
  w.front() = 2.0 * std::numbers::pi * f_lo_hz;
  w.back() = 2.0 * std::numbers::pi * f_hi_hz;
  return w;
}

}  // namespace vvt::lti
