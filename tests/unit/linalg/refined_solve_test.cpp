#include "vvt/linalg/refined_solve.hpp"

#include <gtest/gtest.h>

#include "random_systems.hpp"
#include "vvt/error.hpp"

namespace vvt::linalg {
namespace {

using vvt::test::random_matrix;

TEST(RefinedSolve, ReachesTheDoublePrecisionSolution) {
  for (const int n : {1, 5, 64, 301}) {
    // Diagonally weighted random matrices: condition numbers 10 .. 1e3.
    Eigen::MatrixXd a = random_matrix(n, n, static_cast<unsigned>(n));
    a += 2.0 * std::sqrt(static_cast<double>(n)) * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd b = random_matrix(n, 1, static_cast<unsigned>(n + 1000));
    const auto refined = solve_single_precision_refined(a, b);
    ASSERT_TRUE(refined.has_value()) << n;
    const Eigen::VectorXd exact = a.fullPivLu().solve(b);
    EXPECT_LE((refined->x - exact).norm(), 1e-13 * exact.norm()) << n;
    EXPECT_LE((a * refined->x - b).cwiseAbs().maxCoeff(),
              1e-13 * a.cwiseAbs().maxCoeff() * refined->x.cwiseAbs().maxCoeff() * n)
        << n;
    EXPECT_LE(refined->iterations, 6) << n;
  }
}

TEST(RefinedSolve, RefusesWhatSinglePrecisionCannotFactor) {
  // Hilbert matrix of order 12: condition number ~1e16, far beyond 1 / eps_single.
  Eigen::MatrixXd hilbert(12, 12);
  for (int i = 0; i < 12; ++i) {
    for (int j = 0; j < 12; ++j) hilbert(i, j) = 1.0 / (i + j + 1.0);
  }
  EXPECT_FALSE(solve_single_precision_refined(hilbert, Eigen::VectorXd::Ones(12)).has_value());
  // Exactly singular.
  Eigen::MatrixXd singular = random_matrix(20, 20, 7);
  singular.col(19) = singular.col(3);
  EXPECT_FALSE(solve_single_precision_refined(singular, Eigen::VectorXd::Ones(20)).has_value());
  // Entries beyond the single-precision range.
  Eigen::MatrixXd huge = 1e300 * Eigen::MatrixXd::Identity(3, 3);
  EXPECT_FALSE(solve_single_precision_refined(huge, Eigen::VectorXd::Ones(3)).has_value());
}

TEST(RefinedSolve, BadInputIsAnError) {
  EXPECT_THROW(
      solve_single_precision_refined(Eigen::MatrixXd::Identity(3, 2), Eigen::VectorXd::Ones(3)),
      InvalidArgument);
  EXPECT_THROW(
      solve_single_precision_refined(Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Ones(2)),
      InvalidArgument);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Identity(2, 2);
  nan(0, 1) = std::nan("");
  EXPECT_THROW(solve_single_precision_refined(nan, Eigen::VectorXd::Ones(2)), InvalidArgument);
}

}  // namespace
}  // namespace vvt::linalg
