// Warm-started CARE / DARE (Newton-Kleinman / Hewer from a neighbouring gain): agreement with the
// cold solvers, and the fallback to them when the given gain is unusable.

#include <random>

#include <gtest/gtest.h>

#include "random_systems.hpp"

#include "vvt/linalg/riccati.hpp"

namespace {

using Eigen::MatrixXd;
using vvt::linalg::RiccatiError;
using vvt::linalg::RiccatiFailure;
using vvt::linalg::solve_care;
using vvt::linalg::solve_care_warm;
using vvt::linalg::solve_dare;
using vvt::linalg::solve_dare_warm;

using vvt::test::random_matrix;

double relative_difference(const MatrixXd& x, const MatrixXd& y) {
  return (x - y).norm() / y.norm();
}

struct Problem {
  MatrixXd a, b, q, r;
};

// Random (generally unstable) problem of order n with m inputs and a rank-one output weight.
Problem random_problem(int n, int m, unsigned seed, double q_scale) {
  Problem p;
  p.a = random_matrix(n, n, seed);
  p.b = random_matrix(n, m, seed + 100);
  const MatrixXd c = random_matrix(1, n, seed + 200);
  p.q = q_scale * c.transpose() * c + 1e-3 * MatrixXd::Identity(n, n);
  p.r = MatrixXd::Identity(m, m);
  return p;
}

TEST(CareWarmStart, AgreesWithColdSolveFromNeighbouringGain) {
  for (int n : {2, 3, 8}) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const Problem p = random_problem(n, 2, seed * 7u + static_cast<unsigned>(n), 1.0);
      // Gain of a neighbouring problem, as in one OCC weight update (q changed by 30 %).
      const MatrixXd neighbour_gain = solve_care(p.a, p.b, 1.3 * p.q, p.r).gain;
      const auto cold = solve_care(p.a, p.b, p.q, p.r);
      const auto warm = solve_care_warm(p.a, p.b, p.q, p.r, neighbour_gain);
      EXPECT_TRUE(warm.warm_started) << "n " << n << " seed " << seed;
      EXPECT_LT(relative_difference(warm.x, cold.x), 1e-10) << "n " << n << " seed " << seed;
      EXPECT_LT(relative_difference(warm.gain, cold.gain), 1e-10);
      EXPECT_LT(warm.residual, 1e-12);
      EXPECT_GT(warm.newton_steps, 0);
      EXPECT_GT(warm.condition_estimate, 0.0);
      EXPECT_LT(warm.closed_loop_eigenvalues.real().maxCoeff(), 0.0);
    }
  }
}

TEST(CareWarmStart, FallsBackToColdSolveWhenGainIsNotStabilising) {
  const Problem p = random_problem(3, 1, 11u, 1.0);
  const auto cold = solve_care(p.a, p.b, p.q, p.r);
  // A zero gain leaves the unstable open loop (the random A has an eigenvalue in the RHP).
  ASSERT_GT(p.a.eigenvalues().real().maxCoeff(), 0.0);
  const auto from_zero = solve_care_warm(p.a, p.b, p.q, p.r, MatrixXd::Zero(1, 3));
  EXPECT_FALSE(from_zero.warm_started);
  EXPECT_LT(relative_difference(from_zero.x, cold.x), 1e-12);
  // A destabilising gain (the negated optimal one) and a gain of the wrong shape.
  const auto negated = solve_care_warm(p.a, p.b, p.q, p.r, -cold.gain);
  EXPECT_FALSE(negated.warm_started);
  EXPECT_LT(relative_difference(negated.x, cold.x), 1e-12);
  const auto wrong_shape = solve_care_warm(p.a, p.b, p.q, p.r, MatrixXd::Ones(2, 2));
  EXPECT_FALSE(wrong_shape.warm_started);
  const auto empty = solve_care_warm(p.a, p.b, p.q, p.r, MatrixXd());
  EXPECT_FALSE(empty.warm_started);
  EXPECT_LT(relative_difference(empty.x, cold.x), 1e-12);
}

// The warm start is taken exactly for the stabilising gains (tested through the sign of the first
// Lyapunov solution, not an eigenvalue decomposition): random gains around the optimal one, at
// perturbation sizes from 0.25 to 3 so that both kinds of gain are well represented.
TEST(CareWarmStart, TakenExactlyForStabilisingGains) {
  const Problem p = random_problem(4, 1, 5u, 1.0);
  const auto cold = solve_care(p.a, p.b, p.q, p.r);
  int stabilising = 0, not_stabilising = 0;
  for (unsigned seed = 0; seed < 60; ++seed) {
    const double size = 0.25 + 0.55 * (seed % 6);
    const MatrixXd gain = cold.gain + size * random_matrix(1, 4, 100u + seed);
    const bool stable = (p.a - p.b * gain).eigenvalues().real().maxCoeff() < 0.0;
    const auto warm = solve_care_warm(p.a, p.b, p.q, p.r, gain);
    EXPECT_EQ(warm.warm_started, stable) << "seed " << seed;
    EXPECT_LT(relative_difference(warm.x, cold.x), 1e-9) << "seed " << seed;
    ++(stable ? stabilising : not_stabilising);
  }
  EXPECT_GT(stabilising, 5);
  EXPECT_GT(not_stabilising, 5);
}

TEST(CareWarmStart, StableOpenLoopStartsFromZeroGain) {
  MatrixXd a = random_matrix(4, 4, 3u);
  a -= (a.eigenvalues().real().maxCoeff() + 0.5) * MatrixXd::Identity(4, 4);
  const MatrixXd b = random_matrix(4, 1, 4u);
  const MatrixXd q = MatrixXd::Identity(4, 4);
  const MatrixXd r = MatrixXd::Identity(1, 1);
  const auto warm = solve_care_warm(a, b, q, r, MatrixXd::Zero(1, 4));
  EXPECT_TRUE(warm.warm_started);
  EXPECT_LT(relative_difference(warm.x, solve_care(a, b, q, r).x), 1e-10);
}

TEST(CareWarmStart, HypothesesAreStillChecked) {
  // (A, B) not stabilisable: an unstable uncontrollable mode; any gain is refused with the reason.
  MatrixXd a(2, 2);
  a << 1, 0, 0, -1;
  MatrixXd b(2, 1);
  b << 0, 1;
  try {
    solve_care_warm(a, b, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1), MatrixXd::Zero(1, 2));
    ADD_FAILURE() << "no error";
  } catch (const RiccatiError& e) {
    EXPECT_EQ(e.reason(), RiccatiFailure::not_stabilisable);
  }
}

TEST(DareWarmStart, AgreesWithColdSolveFromNeighbouringGain) {
  for (int n : {2, 3, 8}) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      Problem p = random_problem(n, 1, seed * 13u + static_cast<unsigned>(n), 1.0);
      p.a *= 0.6;  // a mix of stable and unstable discrete modes
      const MatrixXd neighbour_gain = solve_dare(p.a, p.b, 0.7 * p.q, p.r).gain;
      const auto cold = solve_dare(p.a, p.b, p.q, p.r);
      const auto warm = solve_dare_warm(p.a, p.b, p.q, p.r, neighbour_gain);
      EXPECT_TRUE(warm.warm_started) << "n " << n << " seed " << seed;
      EXPECT_LT(relative_difference(warm.x, cold.x), 1e-10) << "n " << n << " seed " << seed;
      EXPECT_LT(relative_difference(warm.gain, cold.gain), 1e-10);
      EXPECT_LT(warm.residual, 1e-12);
      EXPECT_LT(warm.closed_loop_eigenvalues.cwiseAbs().maxCoeff(), 1.0);
    }
  }
}

TEST(DareWarmStart, FallsBackToColdSolveWhenGainIsNotStabilising) {
  MatrixXd a(2, 2);
  a << 1.2, 1, 0, 0.5;
  MatrixXd b(2, 1);
  b << 0, 1;
  const MatrixXd q = MatrixXd::Identity(2, 2);
  const MatrixXd r = MatrixXd::Identity(1, 1);
  const auto cold = solve_dare(a, b, q, r);
  const auto warm = solve_dare_warm(a, b, q, r, MatrixXd::Zero(1, 2));  // leaves z = 1.2
  EXPECT_FALSE(warm.warm_started);
  EXPECT_LT(relative_difference(warm.x, cold.x), 1e-12);
}

}  // namespace
