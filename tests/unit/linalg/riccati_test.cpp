// CARE / DARE: closed forms, residuals on random problems, and each failure reason.

#include "vvt/linalg/riccati.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "random_systems.hpp"

namespace {

using Eigen::MatrixXd;
using vvt::linalg::RiccatiError;
using vvt::linalg::RiccatiFailure;
using vvt::linalg::solve_care;
using vvt::linalg::solve_dare;

using vvt::test::random_matrix;

MatrixXd m1(double v) {
  return MatrixXd::Constant(1, 1, v);
}

RiccatiFailure care_failure(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q,
                            const MatrixXd& r) {
  try {
    solve_care(a, b, q, r);
  } catch (const RiccatiError& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
    return e.reason();
  }
  ADD_FAILURE() << "CARE did not fail";
  return RiccatiFailure::no_convergence;
}

RiccatiFailure dare_failure(const MatrixXd& a, const MatrixXd& b, const MatrixXd& q,
                            const MatrixXd& r) {
  try {
    solve_dare(a, b, q, r);
  } catch (const RiccatiError& e) {
    EXPECT_FALSE(std::string(e.what()).empty());
    return e.reason();
  }
  ADD_FAILURE() << "DARE did not fail";
  return RiccatiFailure::no_convergence;
}

TEST(Care, ScalarClosedForm) {
  // 2 a x - x^2 b^2 / r + q = 0 -> x = r (a + sqrt(a^2 + b^2 q / r)) / b^2 (unstable a).
  const double a = 1.0, b = 2.0, q = 3.0, r = 0.5;
  const auto s = solve_care(m1(a), m1(b), m1(q), m1(r));
  const double x = r * (a + std::sqrt(a * a + b * b * q / r)) / (b * b);
  EXPECT_NEAR(s.x(0, 0), x, 1e-14 * x);
  EXPECT_NEAR(s.gain(0, 0), b * x / r, 1e-13);
  EXPECT_NEAR(s.closed_loop_eigenvalues(0).real(), -std::sqrt(a * a + b * b * q / r), 1e-13);
  EXPECT_LT(s.residual, 1e-15);
}

TEST(Care, DoubleIntegratorClosedForm) {
  // Q = diag(1, 0), R = 1: X = [sqrt2 1; 1 sqrt2], K = [1 sqrt2].
  MatrixXd a = MatrixXd::Zero(2, 2);
  a(0, 1) = 1.0;
  const MatrixXd b = Eigen::Vector2d(0.0, 1.0);
  MatrixXd q = MatrixXd::Zero(2, 2);
  q(0, 0) = 1.0;
  const auto s = solve_care(a, b, q, m1(1.0));
  MatrixXd x(2, 2);
  x << std::sqrt(2.0), 1.0, 1.0, std::sqrt(2.0);
  EXPECT_LT((s.x - x).norm(), 1e-13);
  EXPECT_NEAR(s.gain(0, 0), 1.0, 1e-13);
  EXPECT_NEAR(s.gain(0, 1), std::sqrt(2.0), 1e-13);
}

TEST(Care, RandomProblemsResidualNearMachinePrecision) {
  int well_conditioned = 0;
  for (int n : {1, 2, 3, 5, 8, 12}) {
    for (int m : {1, 2}) {
      const unsigned seed = 1000u + static_cast<unsigned>(10 * n + m);
      const MatrixXd a = random_matrix(n, n, seed);  // generally unstable
      const MatrixXd b = random_matrix(n, m, seed + 1);
      const MatrixXd c = random_matrix(1, n, seed + 2);
      const MatrixXd q = c.transpose() * c;
      const MatrixXd rr = random_matrix(m, m, seed + 3);
      const MatrixXd r = rr * rr.transpose() + MatrixXd::Identity(m, m);
      const auto s = solve_care(a, b, q, r);
      // Backward-stable accuracy: the residual is at rounding level on well-conditioned problems
      // and within a few eps times the condition number on the (random, sometimes nearly
      // uncontrollable) rest.
      if (s.condition_estimate < 1e3) {
        EXPECT_LT(s.residual, 1e-13) << n << "x" << m;
        ++well_conditioned;
      }
      EXPECT_LT(s.residual, 10 * 2.2e-16 * std::max(1.0, s.condition_estimate)) << n << "x" << m;
      EXPECT_LT((s.x - s.x.transpose()).norm(), 1e-12 * (1 + s.x.norm()));
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(s.x).eigenvalues().minCoeff(),
                -1e-9 * s.x.norm());
      EXPECT_LT(s.closed_loop_eigenvalues.real().maxCoeff(), 0.0);
      EXPECT_LT((s.gain - r.llt().solve(b.transpose() * s.x)).norm(), 1e-10 * (1 + s.gain.norm()));
      EXPECT_GE(s.condition_estimate, 0.0);
      EXPECT_TRUE(std::isfinite(s.condition_estimate));
    }
  }
  EXPECT_GE(well_conditioned, 6);
}

TEST(Dare, ScalarClosedForm) {
  const double a = 1.2, b = 0.7, q = 2.0, r = 0.3;
  const auto s = solve_dare(m1(a), m1(b), m1(q), m1(r));
  const double p = r - a * a * r - q * b * b;
  const double x = (-p + std::sqrt(p * p + 4 * b * b * q * r)) / (2 * b * b);
  EXPECT_NEAR(s.x(0, 0), x, 1e-13 * x);
  EXPECT_NEAR(s.gain(0, 0), b * x * a / (r + b * b * x), 1e-13);
  EXPECT_LT(std::abs(s.closed_loop_eigenvalues(0)), 1.0);
  EXPECT_LT(s.residual, 1e-15);
}

TEST(Dare, RandomProblemsResidualNearMachinePrecision) {
  for (int n : {1, 2, 3, 5, 8, 12}) {
    for (int m : {1, 2}) {
      const unsigned seed = 2000u + static_cast<unsigned>(10 * n + m);
      const MatrixXd a = random_matrix(n, n, seed) * (1.3 / std::sqrt(static_cast<double>(n)));
      const MatrixXd b = random_matrix(n, m, seed + 1);
      const MatrixXd c = random_matrix(1, n, seed + 2);
      const MatrixXd q = c.transpose() * c;
      const MatrixXd r = 0.5 * MatrixXd::Identity(m, m);
      const auto s = solve_dare(a, b, q, r);
      EXPECT_LT(s.residual, 1e-13)
          << n << "x" << m << " newton " << s.newton_steps << " it " << s.iterations << " cond "
          << s.condition_estimate << " xnorm " << s.x.norm();
      EXPECT_LT(s.closed_loop_eigenvalues.cwiseAbs().maxCoeff(), 1.0);
      const MatrixXd k = (r + b.transpose() * s.x * b).llt().solve(b.transpose() * s.x * a);
      EXPECT_LT((s.gain - k).norm(), 1e-10 * (1 + k.norm()));
    }
  }
}

TEST(Care, StableZeroWeightGivesZero) {
  const auto s =
      solve_care(-MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 1), MatrixXd::Zero(2, 2), m1(1.0));
  EXPECT_LT(s.x.norm(), 1e-14);
}

TEST(RiccatiFailures, RNotPositiveDefinite) {
  const MatrixXd a = -MatrixXd::Identity(1, 1);
  EXPECT_EQ(care_failure(a, m1(1), m1(1), m1(0.0)), RiccatiFailure::r_not_positive_definite);
  EXPECT_EQ(care_failure(a, m1(1), m1(1), m1(-2.0)), RiccatiFailure::r_not_positive_definite);
  MatrixXd nonsym(2, 2);
  nonsym << 1, 0.5, 0, 1;
  EXPECT_EQ(dare_failure(0.5 * a, MatrixXd::Ones(1, 2), m1(1), nonsym),
            RiccatiFailure::r_not_positive_definite);
}

TEST(RiccatiFailures, NotStabilisable) {
  const MatrixXd a = Eigen::Vector2d(1.0, -1.0).asDiagonal();  // unstable mode 1 not actuated
  const MatrixXd b = Eigen::Vector2d(0.0, 1.0);
  EXPECT_EQ(care_failure(a, b, MatrixXd::Identity(2, 2), m1(1)), RiccatiFailure::not_stabilisable);
  const MatrixXd ad = Eigen::Vector2d(1.5, 0.5).asDiagonal();
  EXPECT_EQ(dare_failure(ad, b, MatrixXd::Identity(2, 2), m1(1)), RiccatiFailure::not_stabilisable);
}

TEST(RiccatiFailures, NotDetectable) {
  const MatrixXd a = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  const MatrixXd q = Eigen::Vector2d(0.0, 1.0).asDiagonal();  // unstable mode not weighted
  EXPECT_EQ(care_failure(a, MatrixXd::Identity(2, 2), q, MatrixXd::Identity(2, 2)),
            RiccatiFailure::not_detectable);
  const MatrixXd ad = Eigen::Vector2d(1.5, 0.5).asDiagonal();
  EXPECT_EQ(dare_failure(ad, MatrixXd::Identity(2, 2), q, MatrixXd::Identity(2, 2)),
            RiccatiFailure::not_detectable);
}

TEST(RiccatiFailures, BoundaryEigenvalues) {
  // Uncontrollable integrator / unobservable oscillator: the Hamiltonian has imaginary eigenvalues.
  const MatrixXd a = Eigen::Vector2d(0.0, -1.0).asDiagonal();
  EXPECT_EQ(care_failure(a, Eigen::Vector2d(0.0, 1.0), MatrixXd::Identity(2, 2), m1(1)),
            RiccatiFailure::boundary_eigenvalues);
  MatrixXd osc(2, 2);
  osc << 0, 1, -1, 0;
  EXPECT_EQ(care_failure(osc, Eigen::Vector2d(0.0, 1.0), MatrixXd::Zero(2, 2), m1(1)),
            RiccatiFailure::boundary_eigenvalues);
  const MatrixXd ad = Eigen::Vector2d(1.0, 0.5).asDiagonal();  // mode on the unit circle
  EXPECT_EQ(dare_failure(ad, Eigen::Vector2d(0.0, 1.0), MatrixXd::Identity(2, 2), m1(1)),
            RiccatiFailure::boundary_eigenvalues);
}

TEST(RiccatiFailures, BadArguments) {
  EXPECT_THROW(
      solve_care(MatrixXd::Ones(2, 3), MatrixXd::Ones(2, 1), MatrixXd::Identity(2, 2), m1(1)),
      vvt::InvalidArgument);
  EXPECT_THROW(
      solve_care(MatrixXd::Identity(2, 2), MatrixXd::Ones(3, 1), MatrixXd::Identity(2, 2), m1(1)),
      vvt::InvalidArgument);
  const MatrixXd indefinite = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  EXPECT_THROW(solve_dare(0.5 * MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 1), indefinite, m1(1)),
               vvt::InvalidArgument);
  EXPECT_THROW(solve_care(-MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 1), MatrixXd::Identity(2, 2),
                          MatrixXd::Identity(2, 2)),
               vvt::InvalidArgument);
}

}  // namespace
