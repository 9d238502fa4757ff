#pragma once
// Linear systems solved by an LU factorization in single precision and iterative refinement with
// double-precision residuals (the scheme of LAPACK's dsgesv): the single-precision factorization
// runs at twice the SIMD width, and for a matrix with condition number well below 1 / eps_single
// the refinement converges to the double-precision solution in a few steps.

#include <optional>

#include <Eigen/Dense>

namespace vvt::linalg {

struct RefinedSolution {
  Eigen::VectorXd x;
  int iterations = 0;  // refinement steps taken
};

// Solves A x = b. Returns nothing when the refinement does not converge to double precision
// (A too ill-conditioned for a single-precision factor, or singular): the caller then solves in
// double precision, where it can also measure the conditioning. Throws InvalidArgument on
// non-square A, mismatched b or non-finite values.
std::optional<RefinedSolution> solve_single_precision_refined(const Eigen::MatrixXd& a,
                                                              const Eigen::VectorXd& b);

}  // namespace vvt::linalg
