#pragma once
// Internal helpers of vvt_lti: diagonal balancing before eigenvalue computations, the
// characteristic polynomial from the real Schur form, and small matrix utilities.

#include <Eigen/Dense>

namespace vvt::lti::detail {

// Diagonal similarity A_bal = D^-1 A D with D = diag(scale), powers of two (exact in floating
// point), so that rows and columns have comparable norms (Parlett-Reinsch, as LAPACK dgebal without
// permutations). Companion matrices of transfer functions need it for accurate eigenvalues.
struct Balanced {
  Eigen::MatrixXd a;
  Eigen::VectorXd scale;
};
Balanced balance(const Eigen::MatrixXd& a);

// Eigenvalues of a real square matrix, computed on its balanced form.
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& a);

// Monic characteristic polynomial det(sI - A), descending powers (n+1 coefficients). Built as the
// product of the linear and quadratic factors of the 1x1 and 2x2 blocks of the real Schur form of
// the balanced matrix: real arithmetic, no polynomial root-finding and no complex rounding.
Eigen::VectorXd characteristic_polynomial(const Eigen::MatrixXd& a);

// Polynomial product (descending coefficients).
Eigen::VectorXd poly_multiply(const Eigen::VectorXd& p, const Eigen::VectorXd& q);

// lu.solve(rhs), also for an rhs without columns (Eigen's triangular solve dereferences the empty
// right-hand side, which UBSan reports).
inline Eigen::MatrixXd lu_solve(const Eigen::PartialPivLU<Eigen::MatrixXd>& lu,
                                const Eigen::MatrixXd& rhs) {
  if (rhs.cols() == 0) return Eigen::MatrixXd(lu.rows(), 0);
  return lu.solve(rhs);
}

}  // namespace vvt::lti::detail
