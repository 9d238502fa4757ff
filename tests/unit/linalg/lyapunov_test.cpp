// Bartels-Stewart Lyapunov / Stein / Sylvester: residuals, closed forms, and refused singular
// cases.

#include "vvt/linalg/lyapunov.hpp"

#include <random>

#include <gtest/gtest.h>

#include "random_systems.hpp"

#include "vvt/error.hpp"

namespace {

using Eigen::MatrixXd;
using vvt::linalg::solve_continuous_lyapunov;
using vvt::linalg::solve_discrete_lyapunov;
using vvt::linalg::solve_sylvester;

using vvt::test::random_matrix;

// A random matrix shifted so that its spectral abscissa is -margin (continuous-stable).
MatrixXd random_stable(int n, unsigned seed, double margin = 0.5) {
  MatrixXd a = random_matrix(n, n, seed);
  const double abscissa = a.eigenvalues().real().maxCoeff();
  return a - (abscissa + margin) * MatrixXd::Identity(n, n);
}

// A random matrix scaled to spectral radius rho (Schur-stable).
MatrixXd random_schur_stable(int n, unsigned seed, double rho = 0.9) {
  MatrixXd a = random_matrix(n, n, seed);
  return a * (rho / a.eigenvalues().cwiseAbs().maxCoeff());
}

TEST(ContinuousLyapunov, ScalarClosedForm) {
  // a x + x a + q = 0 -> x = -q / (2a)
  const auto s =
      solve_continuous_lyapunov(MatrixXd::Constant(1, 1, -3.0), MatrixXd::Constant(1, 1, 4.0));
  EXPECT_NEAR(s.x(0, 0), 4.0 / 6.0, 1e-15);
  EXPECT_LT(s.residual, 1e-15);
}

TEST(ContinuousLyapunov, SecondOrderClosedForm) {
  // x' = [0 1; -wn^2 -2 zeta wn] x + [0; 1] w with unit intensity: the stationary covariance is
  // diag(1 / (4 zeta wn^3), 1 / (4 zeta wn)).
  const double wn = 2.0, zeta = 0.3;
  MatrixXd a(2, 2);
  a << 0, 1, -wn * wn, -2 * zeta * wn;
  MatrixXd q = MatrixXd::Zero(2, 2);
  q(1, 1) = 1.0;
  const auto s = solve_continuous_lyapunov(a, q);
  EXPECT_NEAR(s.x(0, 0), 1.0 / (4 * zeta * wn * wn * wn), 1e-14);
  EXPECT_NEAR(s.x(1, 1), 1.0 / (4 * zeta * wn), 1e-14);
  EXPECT_NEAR(s.x(0, 1), 0.0, 1e-14);
  EXPECT_LT(s.residual, 1e-14);
}

TEST(ContinuousLyapunov, RandomResidualsNearMachinePrecision) {
  for (int n : {1, 2, 3, 5, 8, 16}) {
    const MatrixXd a = random_stable(n, 10u + static_cast<unsigned>(n));
    const MatrixXd g = random_matrix(n, n, 100u + static_cast<unsigned>(n));
    const MatrixXd q = g * g.transpose();
    const auto s = solve_continuous_lyapunov(a, q);
    const double rel =
        (a * s.x + s.x * a.transpose() + q).norm() / (2 * a.norm() * s.x.norm() + q.norm());
    EXPECT_LT(rel, 1e-14) << "n = " << n;
    EXPECT_LT((s.x - s.x.transpose()).norm(), 1e-12 * s.x.norm());
    EXPECT_GT(s.x.ldlt().vectorD().minCoeff(), 0.0)
        << "X of a stable A with Q > 0 is positive definite";
    EXPECT_GE(s.condition_estimate, 0.0);
  }
}

TEST(ContinuousLyapunov, NonSymmetricRightHandSide) {
  const MatrixXd a = random_stable(4, 3);
  const MatrixXd q = random_matrix(4, 4, 4);
  const auto s = solve_continuous_lyapunov(a, q);
  EXPECT_LT((a * s.x + s.x * a.transpose() + q).norm(), 1e-12 * (1 + q.norm()));
}

TEST(ContinuousLyapunov, RefusesSingularCases) {
  MatrixXd integrator = MatrixXd::Zero(2, 2);
  integrator(0, 1) = 1.0;  // double integrator: eigenvalues 0, 0
  EXPECT_THROW(solve_continuous_lyapunov(integrator, MatrixXd::Identity(2, 2)),
               vvt::NumericalError);
  MatrixXd oscillator(2, 2);
  oscillator << 0, 5, -5, 0;  // +-5i: lambda + conj(lambda) = 0
  EXPECT_THROW(solve_continuous_lyapunov(oscillator, MatrixXd::Identity(2, 2)),
               vvt::NumericalError);
  MatrixXd mirrored = MatrixXd::Zero(2, 2);
  mirrored(0, 0) = 1.0;
  mirrored(1, 1) = -1.0;  // 1 + (-1) = 0
  EXPECT_THROW(solve_continuous_lyapunov(mirrored, MatrixXd::Identity(2, 2)), vvt::NumericalError);
}

TEST(ContinuousLyapunov, RejectsBadShapes) {
  EXPECT_THROW(solve_continuous_lyapunov(MatrixXd::Zero(2, 3), MatrixXd::Identity(2, 2)),
               vvt::InvalidArgument);
  EXPECT_THROW(solve_continuous_lyapunov(-MatrixXd::Identity(2, 2), MatrixXd::Identity(3, 3)),
               vvt::InvalidArgument);
  MatrixXd bad = -MatrixXd::Identity(2, 2);
  bad(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_continuous_lyapunov(bad, MatrixXd::Identity(2, 2)), vvt::InvalidArgument);
}

TEST(DiscreteLyapunov, ScalarClosedForm) {
  // a^2 x - x + q = 0 -> x = q / (1 - a^2)
  const auto s =
      solve_discrete_lyapunov(MatrixXd::Constant(1, 1, 0.8), MatrixXd::Constant(1, 1, 2.0));
  EXPECT_NEAR(s.x(0, 0), 2.0 / (1 - 0.64), 1e-14);
  EXPECT_LT(s.residual, 1e-15);
}

TEST(DiscreteLyapunov, RotationClosedForm) {
  // A = rho * rotation: A A' = rho^2 I, so with Q = I the solution is I / (1 - rho^2).
  const double rho = 0.7, th = 0.9;
  MatrixXd a(2, 2);
  a << rho * std::cos(th), -rho * std::sin(th), rho * std::sin(th), rho * std::cos(th);
  const auto s = solve_discrete_lyapunov(a, MatrixXd::Identity(2, 2));
  EXPECT_LT((s.x - MatrixXd::Identity(2, 2) / (1 - rho * rho)).norm(), 1e-14);
}

TEST(DiscreteLyapunov, RandomResidualsNearMachinePrecision) {
  for (int n : {1, 2, 3, 5, 8, 16}) {
    const MatrixXd a = random_schur_stable(n, 20u + static_cast<unsigned>(n));
    const MatrixXd g = random_matrix(n, 2, 200u + static_cast<unsigned>(n));
    const MatrixXd q = g * g.transpose();
    const auto s = solve_discrete_lyapunov(a, q);
    const double rel = (a * s.x * a.transpose() - s.x + q).norm() /
                       ((a.norm() * a.norm() + 1) * s.x.norm() + q.norm());
    EXPECT_LT(rel, 1e-14) << "n = " << n;
    EXPECT_LT(s.residual, 1e-11) << "n = " << n;
    // Compare with the truncated series sum_k A^k Q A'^k.
    MatrixXd series = MatrixXd::Zero(n, n), term = q;
    for (int k = 0; k < 2000; ++k) {
      series += term;
      term = a * term * a.transpose();
    }
    EXPECT_LT((series - s.x).norm(), 1e-10 * s.x.norm()) << "n = " << n;
  }
}

TEST(DiscreteLyapunov, RefusesSingularCases) {
  EXPECT_THROW(solve_discrete_lyapunov(MatrixXd::Identity(2, 2), MatrixXd::Identity(2, 2)),
               vvt::NumericalError);
  MatrixXd rotation(2, 2);
  rotation << std::cos(0.3), -std::sin(0.3), std::sin(0.3), std::cos(0.3);  // on the unit circle
  EXPECT_THROW(solve_discrete_lyapunov(rotation, MatrixXd::Identity(2, 2)), vvt::NumericalError);
  MatrixXd reciprocal = MatrixXd::Zero(2, 2);
  reciprocal(0, 0) = 2.0;
  reciprocal(1, 1) = 0.5;  // 2 * 0.5 = 1
  EXPECT_THROW(solve_discrete_lyapunov(reciprocal, MatrixXd::Identity(2, 2)), vvt::NumericalError);
  EXPECT_THROW(solve_discrete_lyapunov(MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1)),
               vvt::InvalidArgument);
}

TEST(Sylvester, RandomResiduals) {
  for (int m : {1, 2, 4, 7}) {
    for (int n : {1, 3, 6}) {
      const MatrixXd a = random_stable(m, 30u + static_cast<unsigned>(m));
      const MatrixXd b = random_stable(n, 40u + static_cast<unsigned>(n));
      const MatrixXd c = random_matrix(m, n, 50u + static_cast<unsigned>(m * n));
      const MatrixXd x = solve_sylvester(a, b, c);
      const double rel = (a * x + x * b + c).norm() / ((a.norm() + b.norm()) * x.norm() + c.norm());
      EXPECT_LT(rel, 1e-14) << m << "x" << n;
    }
  }
}

TEST(Sylvester, ScalarAndDiagonalClosedForm) {
  const MatrixXd x = solve_sylvester(MatrixXd::Constant(1, 1, 2.0), MatrixXd::Constant(1, 1, 3.0),
                                     MatrixXd::Constant(1, 1, 10.0));
  EXPECT_NEAR(x(0, 0), -2.0, 1e-15);
  // Diagonal A, B: x_ij = -c_ij / (a_i + b_j)
  const Eigen::Vector2d ad(1.0, -4.0);
  const Eigen::Vector3d bd(2.0, 0.5, 7.0);
  const MatrixXd c = random_matrix(2, 3, 7);
  const MatrixXd y = solve_sylvester(ad.asDiagonal(), bd.asDiagonal(), c);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(y(i, j), -c(i, j) / (ad(i) + bd(j)), 1e-14);
  }
}

TEST(Sylvester, RefusesSharedEigenvalueAndBadShapes) {
  const MatrixXd a = Eigen::Vector2d(1.0, 2.0).asDiagonal();
  const MatrixXd b = Eigen::Vector2d(-2.0, 5.0).asDiagonal();  // -b shares 2 with a
  EXPECT_THROW(solve_sylvester(a, b, MatrixXd::Ones(2, 2)), vvt::NumericalError);
  EXPECT_THROW(solve_sylvester(a, MatrixXd::Identity(3, 3), MatrixXd::Ones(2, 2)),
               vvt::InvalidArgument);
  EXPECT_THROW(solve_sylvester(MatrixXd::Ones(2, 3), b, MatrixXd::Ones(2, 2)),
               vvt::InvalidArgument);
}

}  // namespace
