#pragma once
// Algebraic Riccati equations for LQR / Kalman filter design.
//
//   CARE:  A'X + X A - X B R^-1 B' X + Q = 0,            K = R^-1 B' X
//   DARE:  X = A'X A - A'X B (R + B'X B)^-1 B'X A + Q,   K = (R + B'X B)^-1 B'X A
// with the closed loop A - B K in both.
//
// The stabilising solution is returned (closed loop Hurwitz / Schur). Methods: CARE by the matrix
// sign function of the Hamiltonian (Byers' determinant scaling, Roberts' formula for the stable
// invariant subspace); DARE by the structure-preserving doubling algorithm (SDA). Both are followed
// by Newton refinement steps (Kleinman / Hewer) on the Lyapunov / Stein solver, kept while they
// lower the residual (a refinement step that cannot be solved ends the refinement). For the filter
// equations use the dual: solve_care(A', M', D W D', V).
//
// The solvers return the residual and condition estimate they reach; they do not judge them. The
// caller (e.g. the LQG driver, lqg.hpp) applies its acceptance threshold.
//
// Hypotheses checked before solving (each failure throws RiccatiError with its reason):
//   R symmetric positive definite; (A, B) stabilisable; (A, Q) detectable; no uncontrollable or
//   unobservable mode on the stability boundary (which would put eigenvalues of the Hamiltonian /
//   symplectic pencil on the imaginary axis / unit circle). Q must be symmetric positive
//   semidefinite (InvalidArgument otherwise).

#include <string>

#include <Eigen/Dense>

#include "vvt/error.hpp"

namespace vvt::linalg {

enum class RiccatiFailure {
  r_not_positive_definite,
  not_stabilisable,
  not_detectable,
  boundary_eigenvalues,
  no_convergence,
};

const char* to_string(RiccatiFailure reason);

class RiccatiError : public NumericalError {
 public:
  RiccatiError(RiccatiFailure reason, const std::string& message)
      : NumericalError(message), reason_(reason) {}
  RiccatiFailure reason() const { return reason_; }

 private:
  RiccatiFailure reason_;
};

struct RiccatiSolution {
  Eigen::MatrixXd x;                         // stabilising solution, symmetric PSD
  Eigen::MatrixXd gain;                      // K (u = -K x)
  Eigen::VectorXcd closed_loop_eigenvalues;  // eig(A - B K)
  double residual = 0.0;  // ||Riccati(X)||_F / (||Q||_F + ||A'X||_F + ||XA||_F + ||X G X||_F)
  // Relative condition of X w.r.t. (Q, A, G = B R^-1 B'):
  // (||Q|| + 2||A|| ||X|| + ||G|| ||X||^2) ||Omega^-1|| / ||X||, Omega the closed-loop Lyapunov /
  // Stein operator (||Omega^-1|| estimated from below). Large means ill-conditioned.
  double condition_estimate = 0.0;
  int iterations = 0;         // sign-function or doubling iterations
  int newton_steps = 0;       // accepted refinement steps
  bool warm_started = false;  // true: Newton from the given gain; false: cold sign/doubling solve
};

RiccatiSolution solve_care(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                           const Eigen::MatrixXd& q, const Eigen::MatrixXd& r);

RiccatiSolution solve_dare(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                           const Eigen::MatrixXd& q, const Eigen::MatrixXd& r);

// Warm start for a sequence of nearby problems (e.g. the OCC weight iteration): Newton-Kleinman
// (CARE) / Hewer (DARE) iteration from the gain `initial_gain` of a neighbouring problem, a few
// closed-loop Lyapunov / Stein solves instead of a sign / doubling iteration. The hypotheses are
// checked as in the cold solvers. Falls back to solve_care / solve_dare (warm_started == false)
// when the initial gain is empty, of the wrong shape, not stabilising, or the iteration does not
// reach the cold solver's accuracy. The returned residual is that of the returned X.
RiccatiSolution solve_care_warm(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                                const Eigen::MatrixXd& initial_gain);

RiccatiSolution solve_dare_warm(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                const Eigen::MatrixXd& q, const Eigen::MatrixXd& r,
                                const Eigen::MatrixXd& initial_gain);

}  // namespace vvt::linalg
