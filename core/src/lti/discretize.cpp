#include "vvt/lti/discretize.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include <unsupported/Eigen/MatrixFunctions>

#include "matrix_helpers.hpp"
#include "vvt/error.hpp"
#include "vvt/linalg/describe.hpp"
#include "vvt/numeric_constants.hpp"

namespace vvt::lti {

namespace {

// Tustin frequency scale: alpha = 2/T, or with prewarping w0 / tan(w0 T / 2) so that the response
// at w0 is matched exactly.
double tustin_alpha(double ts, double prewarp_rad_s, const char* what) {
  if (!std::isfinite(prewarp_rad_s) || prewarp_rad_s < 0.0) {
    throw InvalidArgument(std::string(what) + ": prewarp frequency must be >= 0 and finite");
  }
  if (prewarp_rad_s == 0.0) return 2.0 / ts;
  const double half = prewarp_rad_s * ts / 2.0;
  if (half >= std::numbers::pi / 2.0) {
    throw InvalidArgument(std::string(what) + ": prewarp frequency " +
                          std::to_string(prewarp_rad_s) +
                          " rad/s is at or above the Nyquist frequency " +
                          std::to_string(std::numbers::pi / ts) + " rad/s");
  }
  return prewarp_rad_s / std::tan(half);
}

void reject_prewarp_for_zoh(double prewarp_rad_s, const char* what) {
  if (prewarp_rad_s != 0.0)
    throw InvalidArgument(std::string(what) + ": prewarping applies to Tustin only");
}

// LU of a matrix that must be safely invertible, or NumericalError with `why`.
Eigen::PartialPivLU<Eigen::MatrixXd> invertible(const Eigen::MatrixXd& m, const std::string& why) {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(m);
  if (!(lu.rcond() > 1e3 * kEps)) throw NumericalError(why);
  return lu;
}

StateSpace c2d_zoh(const StateSpace& c, double ts) {
  const Eigen::Index n = c.order();
  const Eigen::Index m = c.inputs();
  // expm([[A, B], [0, 0]] T) = [[Ad, Bd], [0, I]].
  Eigen::MatrixXd aug = Eigen::MatrixXd::Zero(n + m, n + m);
  aug.topLeftCorner(n, n) = c.a * ts;
  aug.topRightCorner(n, m) = c.b * ts;
  const Eigen::MatrixXd e = aug.exp();
  if (!e.allFinite()) {
    throw NumericalError("c2d (ZOH): the matrix exponential overflowed; ||A|| T is too large");
  }
  return StateSpace{e.topLeftCorner(n, n), e.topRightCorner(n, m), c.c, c.d, ts};
}

StateSpace c2d_tustin(const StateSpace& c, double ts, double prewarp) {
  const double alpha = tustin_alpha(ts, prewarp, "c2d (Tustin)");
  const Eigen::Index n = c.order();
  const Eigen::MatrixXd id = Eigen::MatrixXd::Identity(n, n);
  const auto lu = invertible(id - c.a / alpha,
                             "c2d (Tustin): A has an eigenvalue at s = " + std::to_string(alpha) +
                                 " (= 2/T), which the bilinear map sends to infinity");
  const Eigen::MatrixXd mi_b = lu.solve(c.b);
  const Eigen::MatrixXd c_mi =
      (id - c.a / alpha).transpose().partialPivLu().solve(c.c.transpose()).transpose();  // C Mi
  // With alpha = 2/T these are the usual formulas; in general T is replaced by 2/alpha.
  StateSpace d;
  d.a = lu.solve(id + c.a / alpha);
  d.b = (2.0 / alpha) * mi_b;
  d.c = c_mi;
  d.d = c.d + (1.0 / alpha) * c.c * mi_b;
  d.ts = ts;
  return d;
}

StateSpace d2c_zoh(const StateSpace& d) {
  const Eigen::Index n = d.order();
  const Eigen::Index m = d.inputs();
  const double a_norm = std::max(1.0, d.a.norm());
  const Eigen::VectorXcd z = detail::eigenvalues(d.a);
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const bool at_zero = std::abs(z(i)) <= 1e3 * kEps * a_norm;
    const bool negative_real = z(i).real() <= 0.0 && std::abs(z(i).imag()) <= 1e-8 * std::abs(z(i));
    if (at_zero || negative_real) {
      throw NumericalError(
          "d2c (ZOH): no real ZOH equivalent: eigenvalue z=" + linalg::describe_complex(z(i)) +
          " on the negative real axis; use Tustin or remove the mode");
    }
  }
  // L = logm([[Ad, Bd], [0, I]]) / T = [[Ac, Bc], [0, 0]] (principal logarithm).
  Eigen::MatrixXd aug = Eigen::MatrixXd::Identity(n + m, n + m);
  aug.topLeftCorner(n, n) = d.a;
  aug.topRightCorner(n, m) = d.b;
  const Eigen::MatrixXd log_aug = aug.log();
  if (!log_aug.allFinite())
    throw NumericalError("d2c (ZOH): the matrix logarithm failed (non-finite result)");
  // A posteriori check: the bottom block row must vanish and expm must give the input back.
  const double scale = std::max(1.0, log_aug.norm());
  const double bottom = log_aug.bottomRows(m).norm();
  const double back = (log_aug.exp() - aug).norm() / std::max(1.0, aug.norm());
  if (bottom > 1e-8 * scale || !(back < 1e-8)) {
    throw NumericalError("d2c (ZOH): the matrix logarithm is inaccurate (residual " +
                         std::to_string(back) +
                         "); the model is too ill-conditioned for a ZOH equivalent, try Tustin");
  }
  return StateSpace{log_aug.topLeftCorner(n, n) / d.ts, log_aug.topRightCorner(n, m) / d.ts, d.c,
                    d.d, 0.0};
}

StateSpace d2c_tustin(const StateSpace& d, double prewarp) {
  const double alpha = tustin_alpha(d.ts, prewarp, "d2c (Tustin)");
  const Eigen::Index n = d.order();
  const Eigen::MatrixXd id = Eigen::MatrixXd::Identity(n, n);
  const Eigen::VectorXcd z = detail::eigenvalues(d.a);
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    if (std::abs(z(i) + 1.0) <= 1e-10) {
      throw NumericalError(
          "d2c (Tustin): eigenvalue z = " + linalg::describe_complex(z(i)) +
          " at -1 has no continuous equivalent (it maps to s = infinity); remove the mode");
    }
  }
  const auto lu = invertible(id + d.a, "d2c (Tustin): I + A is singular (eigenvalue at z = -1)");
  // Exact inverse of c2d_tustin, state by state (E = I + Ad = 2 Mi):
  //   Ac = alpha E^-1 (Ad - I), Bc = alpha E^-1 Bd, Cc = 2 Cd E^-1, Dc = Dd - Cd E^-1 Bd.
  // The transfer function equals algorithms.md §4.2 (Bc = 2 alpha E^-2 Bd, Cc = Cd); only the state
  // scaling differs, chosen here so that c2d(d2c(G)) returns the same matrices.
  const Eigen::MatrixXd e_inv_b = lu.solve(d.b);
  const Eigen::MatrixXd c_e_inv =
      (id + d.a).transpose().partialPivLu().solve(d.c.transpose()).transpose();
  StateSpace c;
  c.a = alpha * lu.solve(d.a - id);
  c.b = alpha * e_inv_b;
  c.c = 2.0 * c_e_inv;
  c.d = d.d - d.c * e_inv_b;
  c.ts = 0.0;
  return c;
}

}  // namespace

StateSpace c2d(const StateSpace& continuous_sys, double ts, Discretization method,
               double prewarp_rad_s) {
  validate(continuous_sys);
  if (continuous_sys.is_discrete()) throw InvalidArgument("c2d: system is already discrete");
  if (!std::isfinite(ts) || ts <= 0.0)
    throw InvalidArgument("c2d: sample period must be > 0 and finite");
  StateSpace out;
  if (continuous_sys.order() == 0) {  // a static gain is the same in both domains
    if (method == Discretization::zoh) reject_prewarp_for_zoh(prewarp_rad_s, "c2d");
    if (method == Discretization::tustin) (void)tustin_alpha(ts, prewarp_rad_s, "c2d (Tustin)");
    out = continuous_sys;
    out.ts = ts;
  } else if (method == Discretization::zoh) {
    reject_prewarp_for_zoh(prewarp_rad_s, "c2d");
    out = c2d_zoh(continuous_sys, ts);
  } else {
    out = c2d_tustin(continuous_sys, ts, prewarp_rad_s);
  }
  validate(out);
  return out;
}

StateSpace d2c(const StateSpace& discrete_sys, Discretization method, double prewarp_rad_s) {
  validate(discrete_sys);
  if (!discrete_sys.is_discrete()) throw InvalidArgument("d2c: system is already continuous");
  StateSpace out;
  if (discrete_sys.order() == 0) {
    if (method == Discretization::zoh) reject_prewarp_for_zoh(prewarp_rad_s, "d2c");
    if (method == Discretization::tustin)
      (void)tustin_alpha(discrete_sys.ts, prewarp_rad_s, "d2c (Tustin)");
    out = discrete_sys;
    out.ts = 0.0;
  } else if (method == Discretization::zoh) {
    reject_prewarp_for_zoh(prewarp_rad_s, "d2c");
    out = d2c_zoh(discrete_sys);
  } else {
    out = d2c_tustin(discrete_sys, prewarp_rad_s);
  }
  validate(out);
  return out;
}

}  // namespace vvt::lti
