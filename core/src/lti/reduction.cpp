#include "vvt/lti/reduction.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "matrix_helpers.hpp"
#include "vvt/error.hpp"
#include "vvt/linalg/lyapunov.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/numeric_constants.hpp"

namespace vvt::lti {

namespace {

std::string num(double x) {
  std::ostringstream out;
  out.precision(6);
  out << x;
  return out.str();
}

// Continuous-time equivalent of a pole: s itself, or ln(z)/T (principal branch) for discrete
// systems.
std::complex<double> continuous_pole(std::complex<double> p, const StateSpace& sys) {
  return sys.is_discrete() ? std::log(p) / sys.ts : p;
}

}  // namespace

ResonanceRemoval remove_resonance(const StateSpace& sys, double target_hz, bool keep_dc_gain,
                                  double tolerance_rel) {
  validate(sys);
  if (!std::isfinite(target_hz) || target_hz <= 0.0) {
    throw InvalidArgument("remove_resonance: target frequency must be > 0 Hz, got " +
                          num(target_hz));
  }
  if (!std::isfinite(tolerance_rel) || tolerance_rel <= 0.0) {
    throw InvalidArgument("remove_resonance: tolerance must be > 0");
  }
  const Eigen::Index n = sys.order();
  if (n < 2)
    throw InvalidArgument("remove_resonance: a system of order " + std::to_string(n) +
                          " has no pole pair");

  // Work in balanced coordinates (diagonal similarity: the transfer function is unchanged).
  const detail::Balanced bal = detail::balance(sys.a);
  const Eigen::MatrixXd& a = bal.a;
  const Eigen::MatrixXd b = bal.scale.cwiseInverse().asDiagonal() * sys.b;
  const Eigen::MatrixXd c = sys.c * bal.scale.asDiagonal();

  Eigen::EigenSolver<Eigen::MatrixXd> eig(a, true);
  if (eig.info() != Eigen::Success)
    throw NumericalError("remove_resonance: eigenvalue computation failed");
  const Eigen::VectorXcd lambda = eig.eigenvalues();

  // The oscillatory pair (Im > 0 member) whose natural frequency is nearest the target.
  Eigen::Index best = -1;
  double best_hz = 0.0;
  for (Eigen::Index i = 0; i < lambda.size(); ++i) {
    if (!(lambda(i).imag() > 0.0)) continue;
    const double hz = std::abs(continuous_pole(lambda(i), sys)) / (2.0 * std::numbers::pi);
    if (best < 0 || std::abs(hz - target_hz) < std::abs(best_hz - target_hz)) {
      best = i;
      best_hz = hz;
    }
  }
  if (best < 0)
    throw InvalidArgument("remove_resonance: the system has no oscillatory (complex) pole pair");
  if (std::abs(best_hz - target_hz) > tolerance_rel * target_hz) {
    throw InvalidArgument("remove_resonance: no oscillatory pole pair within " +
                          num(100.0 * tolerance_rel) + " % of " + num(target_hz) +
                          " Hz; the nearest is at " + num(best_hz) + " Hz");
  }
  const std::complex<double> s_removed = continuous_pole(lambda(best), sys);

  // Orthonormal basis [Q1 Q2] with Q2 spanning the pair's real invariant subspace span{Re v, Im v}.
  const Eigen::VectorXcd v = eig.eigenvectors().col(best);
  Eigen::MatrixXd pair_basis(n, 2);
  pair_basis << v.real(), v.imag();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(pair_basis);
  const Eigen::MatrixXd h = qr.householderQ();
  Eigen::MatrixXd q(n, n);
  q << h.rightCols(n - 2), h.leftCols(2);

  // Q' A Q = [[T11, T12], [T21, T22]] with T12 = Q1' A Q2 = 0 (A Q2 = Q2 T22).
  const Eigen::MatrixXd t = q.transpose() * a * q;
  const Eigen::Index r = n - 2;
  const double leak = t.topRightCorner(r, 2).norm();
  if (leak > 1e-8 * a.norm()) {
    throw NumericalError("remove_resonance: the invariant subspace of the " + num(best_hz) +
                         " Hz pair is ill-determined (residual " + num(leak / a.norm()) +
                         "); the mode is (nearly) defective or not separated from the others");
  }
  const Eigen::MatrixXd t11 = t.topLeftCorner(r, r);
  const Eigen::MatrixXd t21 = t.bottomLeftCorner(2, r);
  const Eigen::MatrixXd t22 = t.bottomRightCorner(2, 2);

  // Decouple with X = [[I, 0], [Z, I]]: X^-1 T X = diag(T11, T22) iff T22 Z - Z T11 + T21 = 0.
  const Eigen::MatrixXd z =
      r == 0 ? Eigen::MatrixXd(2, 0) : linalg::solve_sylvester(t22, -t11, t21);
  const Eigen::MatrixXd qb = q.transpose() * b;
  const Eigen::MatrixXd cq = c * q;
  const Eigen::MatrixXd b1 = qb.topRows(r);
  const Eigen::MatrixXd b2 = qb.bottomRows(2) - z * b1;
  const Eigen::MatrixXd c1 = cq.leftCols(r) + cq.rightCols(2) * z;
  const Eigen::MatrixXd c2 = cq.rightCols(2);

  ResonanceRemoval out;
  out.removed_frequency_hz = best_hz;
  out.removed_damping = -s_removed.real() / std::abs(s_removed);
  out.reduced = StateSpace{t11, b1, c1, sys.d, sys.ts};
  if (keep_dc_gain) {
    // Residualise the removed mode: its contribution at s = 0 (z = 1) moves into D.
    if (sys.is_discrete()) {
      out.reduced.d = sys.d + c2 * (Eigen::Matrix2d::Identity() - t22).partialPivLu().solve(b2);
    } else {
      out.reduced.d = sys.d - c2 * t22.partialPivLu().solve(b2);
    }
  }
  validate(out.reduced);
  return out;
}

BalancedReduction balanced_truncation(const StateSpace& stable_sys, int order, bool match_dc) {
  validate(stable_sys);
  const StateSpace& sys = stable_sys;
  const Eigen::Index n = sys.order();
  if (order < 0 || order > n) {
    throw InvalidArgument("balanced_truncation: order must be in 0.." + std::to_string(n) +
                          ", got " + std::to_string(order));
  }
  if (!is_stable(sys)) {
    throw InvalidArgument(std::string("balanced_truncation: the system is not stable (largest ") +
                          (sys.is_discrete() ? "|z| = " : "Re s = ") + num(spectral_bound(sys)) +
                          "); Gramians exist only for stable systems");
  }
  BalancedReduction out;
  if (n == 0) {
    out.reduced = sys;
    out.hankel_singular_values = Eigen::VectorXd(0);
    return out;
  }

  // Gramians in balanced coordinates (better-scaled Lyapunov equations; same Hankel values).
  const detail::Balanced bal = detail::balance(sys.a);
  const Eigen::MatrixXd& a = bal.a;
  const Eigen::MatrixXd b = bal.scale.cwiseInverse().asDiagonal() * sys.b;
  const Eigen::MatrixXd c = sys.c * bal.scale.asDiagonal();
  const Eigen::MatrixXd bb = b * b.transpose();
  const Eigen::MatrixXd cc = c.transpose() * c;
  const Eigen::MatrixXd at = a.transpose();
  // The driver checks its kernel: a Gramian that does not satisfy its equation would give wrong
  // Hankel values, so it is an error rather than a reduction.
  const auto gramian = [&](const Eigen::MatrixXd& m, const Eigen::MatrixXd& rhs, const char* name) {
    const linalg::LyapunovSolution s = sys.is_discrete()
                                           ? linalg::solve_discrete_lyapunov(m, rhs)
                                           : linalg::solve_continuous_lyapunov(m, rhs);
    if (!(s.residual <= linalg::kLyapunovResidualLimit)) {
      std::ostringstream msg;
      msg << "balanced_truncation: the " << name << " Gramian has relative residual " << s.residual
          << ", above the accepted " << linalg::kLyapunovResidualLimit << " (condition estimate "
          << s.condition_estimate << ")";
      throw InaccurateSolution(std::string(name) + " Gramian", s.residual,
                               linalg::kLyapunovResidualLimit, msg.str());
    }
    return s.x;
  };
  const Eigen::MatrixXd wc = gramian(a, bb, "controllability");
  const Eigen::MatrixXd wo = gramian(at, cc, "observability");

  // Square-root factors W = L L' from the symmetric eigendecomposition (robust when W is only
  // semidefinite, where Cholesky would fail); negative rounding-level eigenvalues are clipped.
  const auto factor = [](const Eigen::MatrixXd& w) {
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (w + w.transpose()));
    if (es.info() != Eigen::Success)
      throw NumericalError("balanced_truncation: Gramian eigendecomposition failed");
    return Eigen::MatrixXd(es.eigenvectors() *
                           es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal());
  };
  const Eigen::MatrixXd lc = factor(wc);
  const Eigen::MatrixXd lo = factor(wo);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(lo.transpose() * lc,
                                              Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd sigma = svd.singularValues();
  out.hankel_singular_values = sigma;
  out.error_bound = 2.0 * sigma.tail(n - order).sum();

  // Numerically minimal order: Hankel values above rounding level relative to the largest.
  const double floor = 1e3 * kEps * static_cast<double>(n) * sigma(0);
  Eigen::Index minimal = 0;
  while (minimal < n && sigma(minimal) > floor) ++minimal;
  if (order > minimal) {
    throw NumericalError("balanced_truncation: order " + std::to_string(order) +
                         " exceeds the numerically minimal order " + std::to_string(minimal) +
                         " (the remaining Hankel singular values are at rounding level)");
  }
  // Balance the minimal part (truncating modes with zero Hankel value changes nothing).
  const Eigen::Index m = match_dc ? minimal : order;
  const Eigen::VectorXd inv_sqrt = sigma.head(m).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd tr = lc * svd.matrixV().leftCols(m) * inv_sqrt.asDiagonal();
  const Eigen::MatrixXd tl =
      inv_sqrt.asDiagonal() * svd.matrixU().leftCols(m).transpose() * lo.transpose();
  const Eigen::MatrixXd ab = tl * a * tr;
  const Eigen::MatrixXd bbal = tl * b;
  const Eigen::MatrixXd cbal = c * tr;

  if (!match_dc || order == m) {
    out.reduced = StateSpace{ab.topLeftCorner(order, order), bbal.topRows(order),
                             cbal.leftCols(order), sys.d, sys.ts};
    validate(out.reduced);
    return out;
  }
  // Singular perturbation approximation: the fast (weak) states are residualised at s = 0 / z = 1:
  // continuous 0 = A21 x1 + A22 x2 + B2 u, discrete x2 = A21 x1 + A22 x2 + B2 u.
  const Eigen::Index k = order;
  const Eigen::Index rest = m - k;
  const Eigen::MatrixXd a11 = ab.topLeftCorner(k, k);
  const Eigen::MatrixXd a12 = ab.topRightCorner(k, rest);
  const Eigen::MatrixXd a21 = ab.bottomLeftCorner(rest, k);
  const Eigen::MatrixXd a22 = ab.bottomRightCorner(rest, rest);
  const Eigen::MatrixXd b1 = bbal.topRows(k);
  const Eigen::MatrixXd b2 = bbal.bottomRows(rest);
  const Eigen::MatrixXd c1 = cbal.leftCols(k);
  const Eigen::MatrixXd c2 = cbal.rightCols(rest);
  // x2 = M^-1 (A21 x1 + B2 u) with M = I - A22 (discrete) or M = -A22 (continuous).
  const Eigen::MatrixXd mm = sys.is_discrete()
                                 ? Eigen::MatrixXd(Eigen::MatrixXd::Identity(rest, rest) - a22)
                                 : Eigen::MatrixXd(-a22);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(mm);
  if (!(lu.rcond() > 1e3 * kEps)) {
    throw NumericalError(
        "balanced_truncation: the residualised block is singular; use plain truncation");
  }
  const Eigen::MatrixXd x_a = detail::lu_solve(lu, a21);
  const Eigen::MatrixXd x_b = lu.solve(b2);
  out.reduced =
      StateSpace{a11 + a12 * x_a, b1 + a12 * x_b, c1 + c2 * x_a, sys.d + c2 * x_b, sys.ts};
  validate(out.reduced);
  return out;
}

}  // namespace vvt::lti
