// CARE by the Hamiltonian matrix sign function, DARE by structure-preserving doubling, both refined
// by Newton steps on the Lyapunov / Stein solver. See riccati.hpp for the equations and hypotheses.

#include "vvt/linalg/riccati.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>

#include <Eigen/Eigenvalues>

#include "vvt/linalg/describe.hpp"
#include "vvt/linalg/lyapunov.hpp"
#include "vvt/numeric_constants.hpp"

namespace vvt::linalg {

namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

void check_shapes(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r,
                  const char* eq) {
  const std::string name(eq);
  if (a.rows() != a.cols())
    throw InvalidArgument(name + ": A must be square, got " + describe_shape(a));
  const Index n = a.rows();
  if (n == 0) throw InvalidArgument(name + ": A is empty");
  if (b.rows() != n || b.cols() == 0)
    throw InvalidArgument(name + ": B must have " + std::to_string(n) + " rows, got " +
                          describe_shape(b));
  if (q.rows() != n || q.cols() != n)
    throw InvalidArgument(name + ": Q must be " + describe_shape(a) + ", got " + describe_shape(q));
  if (r.rows() != b.cols() || r.cols() != b.cols()) {
    throw InvalidArgument(name + ": R must be " + std::to_string(b.cols()) + "x" +
                          std::to_string(b.cols()) + ", got " + describe_shape(r));
  }
  if (!a.allFinite() || !b.allFinite() || !q.allFinite() || !r.allFinite()) {
    throw InvalidArgument(name + ": matrices contain non-finite entries");
  }
  const double qs = std::max(1.0, q.norm());
  if ((q - q.transpose()).norm() > 1e-10 * qs)
    throw InvalidArgument(name + ": Q must be symmetric");
  Eigen::SelfAdjointEigenSolver<MatrixXd> qe(0.5 * (q + q.transpose()));
  if (qe.eigenvalues().minCoeff() < -1e-10 * qs) {
    throw InvalidArgument(name + ": Q must be positive semidefinite (smallest eigenvalue " +
                          std::to_string(qe.eigenvalues().minCoeff()) + ")");
  }
  const double rs = std::max(1.0, r.norm());
  if ((r - r.transpose()).norm() > 1e-10 * rs) {
    throw RiccatiError(RiccatiFailure::r_not_positive_definite,
                       name + ": R must be symmetric positive definite (it is not symmetric)");
  }
  Eigen::SelfAdjointEigenSolver<MatrixXd> re(0.5 * (r + r.transpose()));
  if (!(re.eigenvalues().minCoeff() > 1e3 * kEps * re.eigenvalues().cwiseAbs().maxCoeff())) {
    throw RiccatiError(RiccatiFailure::r_not_positive_definite,
                       name + ": R must be positive definite (smallest eigenvalue " +
                           std::to_string(re.eigenvalues().minCoeff()) + ")");
  }
}

// Smallest singular value of [A - lambda I, B] (columns == true) or [A - lambda I; B] (rows).
double pbh_sigma_min(const MatrixXd& a, std::complex<double> lambda, const MatrixXd& bn,
                     bool columns) {
  const Index n = a.rows();
  MatrixXcd shifted = a.cast<std::complex<double>>();
  shifted.diagonal().array() -= lambda;
  MatrixXcd m;
  if (columns) {
    m.resize(n, n + bn.cols());
    m << shifted, bn.cast<std::complex<double>>();
  } else {
    m.resize(n + bn.rows(), n);
    m << shifted, bn.cast<std::complex<double>>();
  }
  Eigen::JacobiSVD<MatrixXcd> svd(m);
  return svd.singularValues()(svd.singularValues().size() - 1);
}

// Checks stabilisability of (A, B), detectability of (A, Q) and the absence of uncontrollable or
// unobservable modes on the boundary (Re = 0, or |z| = 1 when discrete), by PBH rank tests on the
// modes that are not strictly stable.
void check_hypotheses(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, bool discrete,
                      const char* eq) {
  const double scale = std::max(1.0, a.norm());
  const double boundary_tol = 1e-9 * scale;
  const double rank_tol = 1e-8 * scale;
  const MatrixXd bn = b / std::max(b.norm(), std::numeric_limits<double>::min());
  const MatrixXd qn = q / std::max(q.norm(), std::numeric_limits<double>::min());
  const Eigen::VectorXcd eig = a.eigenvalues();
  for (const auto& lambda : eig) {
    const double distance = discrete ? std::abs(lambda) - 1.0 : lambda.real();  // > 0: unstable
    const bool boundary = std::abs(distance) <= boundary_tol;
    if (distance < -boundary_tol) continue;
    const std::string where =
        discrete ? (boundary ? "on the unit circle" : "outside the unit circle")
                 : (boundary ? "on the imaginary axis" : "in the right half plane");
    if (pbh_sigma_min(a, lambda, bn, true) <= rank_tol) {
      throw RiccatiError(
          boundary ? RiccatiFailure::boundary_eigenvalues : RiccatiFailure::not_stabilisable,
          std::string(eq) + ": (A, B) " +
              (boundary ? "has an uncontrollable mode" : "is not stabilisable: mode") + " at " +
              describe_complex(lambda) + " " + where +
              (boundary ? " (eigenvalues of the Riccati pencil on the stability boundary)"
                        : " is uncontrollable"));
    }
    if (q.norm() == 0.0 || pbh_sigma_min(a, lambda, qn, false) <= rank_tol) {
      throw RiccatiError(
          boundary ? RiccatiFailure::boundary_eigenvalues : RiccatiFailure::not_detectable,
          std::string(eq) + ": (A, Q) " +
              (boundary ? "has an unobservable mode" : "is not detectable: mode") + " at " +
              describe_complex(lambda) + " " + where +
              (boundary ? " (eigenvalues of the Riccati pencil on the stability boundary)"
                        : " is unobservable"));
    }
  }
}

struct Evaluation {
  MatrixXd gain;
  MatrixXd closed_loop;
  double residual = 0.0;
};

Evaluation evaluate_care(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q,
                         const Eigen::LLT<MatrixXd>& r_llt, const MatrixXd& g, const MatrixXd& x) {
  Evaluation e;
  e.gain = r_llt.solve(b.transpose() * x);
  e.closed_loop = a - b * e.gain;
  const MatrixXd ax = a.transpose() * x;
  const MatrixXd xgx = x * g * x;
  const MatrixXd res = ax + ax.transpose() - xgx + q;
  e.residual = res.norm() /
               std::max(q.norm() + 2 * ax.norm() + xgx.norm(), std::numeric_limits<double>::min());
  return e;
}

Evaluation evaluate_dare(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r,
                         const MatrixXd& x) {
  Evaluation e;
  const MatrixXd bx = b.transpose() * x;
  const MatrixXd s = r + bx * b;
  const MatrixXd bxa = bx * a;
  e.gain = s.llt().solve(bxa);
  e.closed_loop = a - b * e.gain;
  const MatrixXd axa = a.transpose() * x * a;
  const MatrixXd corr = bxa.transpose() * e.gain;
  const MatrixXd res = axa - x - corr + q;
  e.residual = res.norm() / std::max(q.norm() + x.norm() + axa.norm() + corr.norm(),
                                     std::numeric_limits<double>::min());
  return e;
}

bool is_stable(const Eigen::VectorXcd& eig, bool discrete) {
  for (const auto& p : eig) {
    if (discrete ? !(std::abs(p) < 1.0) : !(p.real() < 0.0)) return false;
  }
  return true;
}

RiccatiError no_stabilising(const char* eq, const std::string& why) {
  return RiccatiError(RiccatiFailure::no_convergence,
                      std::string(eq) + ": no stabilising solution found (" + why + ")");
}

// Byers-type relative condition number of X with respect to (Q, A, G), from an estimate of
// ||Omega^-1|| (Omega the closed-loop Lyapunov/Stein operator):
//   (||Q|| + 2 ||A|| ||X|| + ||G|| ||X||^2) ||Omega^-1|| / ||X||.
double relative_condition(double omega_inverse, const MatrixXd& q, const MatrixXd& a,
                          const MatrixXd& g, const MatrixXd& x) {
  const double xn = x.norm();
  const double perturbation = q.norm() + 2 * a.norm() * xn + g.norm() * xn * xn;
  return xn > 0.0 ? omega_inverse * perturbation / xn : omega_inverse;
}

// Lower bound on ||Omega^-1|| of the closed-loop Lyapunov / Stein operator; infinite when that
// operator is numerically singular (the solution is then as ill-conditioned as it gets).
double closed_loop_inverse_norm(const MatrixXd& closed_loop, bool discrete) {
  const MatrixXd identity = MatrixXd::Identity(closed_loop.rows(), closed_loop.cols());
  try {
    return (discrete ? solve_discrete_lyapunov(closed_loop.transpose(), identity)
                     : solve_continuous_lyapunov(closed_loop.transpose(), identity))
        .condition_estimate;
  } catch (const NumericalError&) {
    return std::numeric_limits<double>::infinity();
  }
}

void symmetrize(MatrixXd& x) {
  x = 0.5 * (x + x.transpose()).eval();
}

// X >= 0 up to rounding: the pivots of a pivoted LDLT are not below -1e3 eps max|pivot|.
bool positive_semidefinite(const MatrixXd& x) {
  const Eigen::LDLT<MatrixXd> ldlt(0.5 * (x + x.transpose()));
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::VectorXd d = ldlt.vectorD();
  return d.allFinite() && d.minCoeff() >= -1e3 * kEps * d.cwiseAbs().maxCoeff();
}

}  // namespace

const char* to_string(RiccatiFailure reason) {
  switch (reason) {
    case RiccatiFailure::r_not_positive_definite:
      return "R not positive definite";
    case RiccatiFailure::not_stabilisable:
      return "not stabilisable";
    case RiccatiFailure::not_detectable:
      return "not detectable";
    case RiccatiFailure::boundary_eigenvalues:
      return "eigenvalues on the stability boundary";
    case RiccatiFailure::no_convergence:
      return "no convergence";
  }
  return "unknown";
}

RiccatiSolution solve_care(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q_in,
                           const MatrixXd& r_in) {
  check_shapes(a, b, q_in, r_in, "CARE");
  const MatrixXd q = 0.5 * (q_in + q_in.transpose());
  const MatrixXd r = 0.5 * (r_in + r_in.transpose());
  check_hypotheses(a, b, q, false, "CARE");
  const Index n = a.rows();
  const Eigen::LLT<MatrixXd> r_llt(r);
  MatrixXd g = b * r_llt.solve(b.transpose());
  symmetrize(g);

  // Matrix sign function of H = [A, -G; -Q, -A'] by the scaled Newton iteration.
  MatrixXd z(2 * n, 2 * n);
  z << a, -g, -q, -a.transpose();
  RiccatiSolution out;
  bool scaling = true, converged = false;
  double previous_change = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 100; ++it) {
    Eigen::PartialPivLU<MatrixXd> lu(z);
    double log_det = 0.0;
    const auto& lu_matrix = lu.matrixLU();
    for (Index i = 0; i < 2 * n; ++i) {
      const double d = std::abs(lu_matrix(i, i));
      if (!(d > 0.0)) {
        throw RiccatiError(RiccatiFailure::boundary_eigenvalues,
                           "CARE: the Hamiltonian is singular (eigenvalue at 0)");
      }
      log_det += std::log(d);
    }
    const double c = scaling ? std::exp(-log_det / static_cast<double>(2 * n)) : 1.0;
    const MatrixXd next = 0.5 * (c * z + lu.inverse() / c);
    const double change =
        (next - z).norm() / std::max(next.norm(), std::numeric_limits<double>::min());
    z = next;
    out.iterations = it + 1;
    if (!z.allFinite()) break;
    if (change < 1e-2) scaling = false;
    // Quadratic convergence: stop at rounding level, or when the change stops decreasing there.
    if (change < 1e3 * kEps || (change < 1e-8 && change >= previous_change)) {
      converged = true;
      break;
    }
    previous_change = change;
  }
  if (!converged) throw no_stabilising("CARE", "the Hamiltonian sign iteration did not converge");

  // Columns of [I; X] span null(sign(H) + I): [S12; S22 + I] X = -[S11 + I; S21].
  MatrixXd lhs(2 * n, n), rhs(2 * n, n);
  lhs << z.topRightCorner(n, n), z.bottomRightCorner(n, n) + MatrixXd::Identity(n, n);
  rhs << z.topLeftCorner(n, n) + MatrixXd::Identity(n, n), z.bottomLeftCorner(n, n);
  const Eigen::ColPivHouseholderQR<MatrixXd> qr(lhs);
  if (qr.rank() < n) throw no_stabilising("CARE", "the stable invariant subspace is not a graph");
  MatrixXd x = -qr.solve(rhs);
  symmetrize(x);
  if (!x.allFinite()) throw no_stabilising("CARE", "non-finite solution");

  Evaluation ev = evaluate_care(a, b, q, r_llt, g, x);
  if (!is_stable(ev.closed_loop.eigenvalues(), false))
    throw no_stabilising("CARE", "closed loop not stable");
  // Newton-Kleinman refinement: (A - BK)' X + X (A - BK) + Q + K' R K = 0.
  // A refinement step is optional: a closed-loop equation too close to singular to solve ends the
  // refinement, not the solve (the caller judges the residual it gets).
  for (int step = 0; step < 3 && ev.residual > 10 * kEps; ++step) {
    LyapunovSolution ly;
    try {
      ly = solve_continuous_lyapunov(ev.closed_loop.transpose(),
                                     q + ev.gain.transpose() * r * ev.gain);
    } catch (const NumericalError&) {
      break;
    }
    out.condition_estimate = ly.condition_estimate;
    const Evaluation trial = evaluate_care(a, b, q, r_llt, g, ly.x);
    if (!(trial.residual < ev.residual)) break;
    x = ly.x;
    ev = trial;
    ++out.newton_steps;
  }
  if (out.condition_estimate == 0.0) {
    out.condition_estimate = closed_loop_inverse_norm(ev.closed_loop, false);
  }
  out.condition_estimate = relative_condition(out.condition_estimate, q, a, g, x);
  out.x = x;
  out.gain = ev.gain;
  out.residual = ev.residual;
  out.closed_loop_eigenvalues = ev.closed_loop.eigenvalues();
  if (!is_stable(out.closed_loop_eigenvalues, false))
    throw no_stabilising("CARE", "closed loop not stable");
  return out;
}

RiccatiSolution solve_dare(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q_in,
                           const MatrixXd& r_in) {
  check_shapes(a, b, q_in, r_in, "DARE");
  const MatrixXd q = 0.5 * (q_in + q_in.transpose());
  const MatrixXd r = 0.5 * (r_in + r_in.transpose());
  check_hypotheses(a, b, q, true, "DARE");
  const Index n = a.rows();
  const MatrixXd identity = MatrixXd::Identity(n, n);

  // Structure-preserving doubling: H_k -> X quadratically.
  MatrixXd ak = a;
  MatrixXd gk = b * r.llt().solve(b.transpose());
  MatrixXd hk = q;
  symmetrize(gk);
  RiccatiSolution out;
  bool converged = false;
  for (int it = 0; it < 100; ++it) {
    const Eigen::PartialPivLU<MatrixXd> w(identity + gk * hk);
    const MatrixXd w_a = w.solve(ak);
    const MatrixXd w_g = w.solve(gk);
    MatrixXd h_next = hk + ak.transpose() * hk * w_a;
    MatrixXd g_next = gk + ak * w_g * ak.transpose();
    ak = ak * w_a;
    symmetrize(h_next);
    symmetrize(g_next);
    const double change = (h_next - hk).norm();
    const double size = h_next.norm();
    hk = std::move(h_next);
    gk = std::move(g_next);
    out.iterations = it + 1;
    if (!hk.allFinite() || !gk.allFinite() || !ak.allFinite()) break;
    if (change <= 1e2 * kEps * size || size == 0.0) {
      converged = true;
      break;
    }
  }
  if (!converged) throw no_stabilising("DARE", "the doubling iteration did not converge");
  MatrixXd x = hk;

  Evaluation ev = evaluate_dare(a, b, q, r, x);
  if (!is_stable(ev.closed_loop.eigenvalues(), true))
    throw no_stabilising("DARE", "closed loop not stable");
  // Hewer refinement: (A - BK)' X (A - BK) - X + Q + K' R K = 0.
  for (int step = 0; step < 3 && ev.residual > 10 * kEps; ++step) {
    LyapunovSolution ly;
    try {
      ly = solve_discrete_lyapunov(ev.closed_loop.transpose(),
                                   q + ev.gain.transpose() * r * ev.gain);
    } catch (const NumericalError&) {
      break;  // as in CARE: the refinement ends, the solve does not
    }
    out.condition_estimate = ly.condition_estimate;
    const Evaluation trial = evaluate_dare(a, b, q, r, ly.x);
    if (!(trial.residual < ev.residual)) break;
    x = ly.x;
    ev = trial;
    ++out.newton_steps;
  }
  if (out.condition_estimate == 0.0) {
    out.condition_estimate = closed_loop_inverse_norm(ev.closed_loop, true);
  }
  out.condition_estimate =
      relative_condition(out.condition_estimate, q, a, b * r.llt().solve(b.transpose()), x);
  out.x = x;
  out.gain = ev.gain;
  out.residual = ev.residual;
  out.closed_loop_eigenvalues = ev.closed_loop.eigenvalues();
  if (!is_stable(out.closed_loop_eigenvalues, true))
    throw no_stabilising("DARE", "closed loop not stable");
  return out;
}

namespace {

// Newton-Kleinman / Hewer from a stabilising gain. Returns false (caller falls back to the cold
// solver) when the gain is unusable or the iteration does not reach rounding level.
bool newton_from_gain(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q, const MatrixXd& r,
                      const MatrixXd& initial_gain, bool discrete, RiccatiSolution& out) {
  const Index n = a.rows();
  if (initial_gain.rows() != b.cols() || initial_gain.cols() != n || !initial_gain.allFinite())
    return false;
  const Eigen::LLT<MatrixXd> r_llt(r);
  MatrixXd g = b * r_llt.solve(b.transpose());
  symmetrize(g);
  MatrixXd gain = initial_gain;
  MatrixXd closed_loop = a - b * gain;
  constexpr int kMaxSteps = 50;
  double best_residual = std::numeric_limits<double>::infinity(), previous = best_residual;
  double omega_inverse = 0.0;
  MatrixXd best_x;
  Evaluation best;
  int steps = 0;
  try {
    for (; steps < kMaxSteps; ++steps) {
      const MatrixXd rhs = q + gain.transpose() * r * gain;
      const LyapunovSolution ly = discrete
                                      ? solve_discrete_lyapunov(closed_loop.transpose(), rhs)
                                      : solve_continuous_lyapunov(closed_loop.transpose(), rhs);
      // The initial gain must be stabilising. With (A, Q) detectable (checked by the caller) and
      // R > 0, the closed loop of a gain is stable iff its Lyapunov / Stein solution is positive
      // semidefinite: an LDLT test instead of an eigenvalue decomposition.
      if (steps == 0 && !positive_semidefinite(ly.x)) return false;
      const Evaluation ev =
          discrete ? evaluate_dare(a, b, q, r, ly.x) : evaluate_care(a, b, q, r_llt, g, ly.x);
      if (!std::isfinite(ev.residual)) return false;
      if (ev.residual < best_residual) {
        best_residual = ev.residual;
        best_x = ly.x;
        best = ev;
        omega_inverse = ly.condition_estimate;
      }
      // Quadratic convergence: stop at rounding level or when the residual stops falling there.
      if (ev.residual <= 10 * kEps || (ev.residual < 1e-10 && ev.residual >= previous)) break;
      previous = ev.residual;
      gain = ev.gain;
      closed_loop = ev.closed_loop;
    }
  } catch (const NumericalError&) {
    return false;  // singular closed-loop Lyapunov equation: the iterate was not stabilising
  }
  if (!(best_residual <= 1e-12)) return false;
  out.closed_loop_eigenvalues = best.closed_loop.eigenvalues();
  if (!is_stable(out.closed_loop_eigenvalues, discrete)) return false;
  out.x = best_x;
  out.gain = best.gain;
  out.residual = best_residual;
  out.condition_estimate = relative_condition(omega_inverse, q, a, g, best_x);
  out.iterations = 0;
  out.newton_steps = steps + 1;
  out.warm_started = true;
  return true;
}

// Warm start shared by CARE and DARE: Newton from the given gain, else the cold solver.
RiccatiSolution solve_warm(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q_in,
                           const MatrixXd& r_in, const MatrixXd& initial_gain, bool discrete) {
  const char* name = discrete ? "DARE" : "CARE";
  check_shapes(a, b, q_in, r_in, name);
  const MatrixXd q = 0.5 * (q_in + q_in.transpose());
  const MatrixXd r = 0.5 * (r_in + r_in.transpose());
  check_hypotheses(a, b, q, discrete, name);
  RiccatiSolution out;
  if (initial_gain.size() > 0 && newton_from_gain(a, b, q, r, initial_gain, discrete, out)) {
    return out;
  }
  return discrete ? solve_dare(a, b, q_in, r_in) : solve_care(a, b, q_in, r_in);
}

}  // namespace

RiccatiSolution solve_care_warm(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q_in,
                                const MatrixXd& r_in, const MatrixXd& initial_gain) {
  return solve_warm(a, b, q_in, r_in, initial_gain, false);
}

RiccatiSolution solve_dare_warm(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q_in,
                                const MatrixXd& r_in, const MatrixXd& initial_gain) {
  return solve_warm(a, b, q_in, r_in, initial_gain, true);
}

}  // namespace vvt::linalg
