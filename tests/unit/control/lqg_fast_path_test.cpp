// The fast LQG path used by OCC (filter solved once, control Riccati warm-started, §5.3 covariance
// shortcut) against independent oracles: the full 2n x 2n closed-loop Lyapunov / Stein equation,
// the eigenvalues of the full closed-loop matrix, and cold designs.

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "paper_plants.hpp"
#include "vvt/control/lqg.hpp"
#include "vvt/control/occ.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/linalg/lyapunov.hpp"
#include "vvt/lti/discretize.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using namespace vvt::control;

LqgWeights paper_weights(double q, int nu, int nw) {
  LqgWeights w;
  w.q = MatrixXd::Constant(1, 1, q);
  w.r = MatrixXd::Identity(nu, nu);
  if (nu == 2) w.r(1, 1) = 20.0;
  w.wp = MatrixXd::Identity(nw, nw);
  w.v = MatrixXd::Constant(1, 1, 0.01);
  return w;
}

double relative_difference(const MatrixXd& x, const MatrixXd& y) {
  return (x - y).norm() / y.norm();
}

// Every eigenvalue of `expected` has a partner in `actual` (same size) within tol (relative).
void expect_same_spectrum(const Eigen::VectorXcd& actual, const Eigen::VectorXcd& expected,
                          double tol) {
  ASSERT_EQ(actual.size(), expected.size());
  for (const auto& e : expected) {
    double best = 1e300;
    for (const auto& a : actual) best = std::min(best, std::abs(a - e));
    EXPECT_LT(best, tol * std::max(1.0, std::abs(e))) << e;
  }
}

void check_against_full_equation(const LqgPlant& p, const LqgWeights& w) {
  const LqgDesign d = design_lqg(p, w);
  const Eigen::Index n = p.a.rows();
  MatrixXd noise = MatrixXd::Zero(2 * n, 2 * n);
  noise.topLeftCorner(n, n) = p.dp * w.wp * p.dp.transpose();
  noise.bottomRightCorner(n, n) = d.f * w.v * d.f.transpose();
  const MatrixXd full = p.ts > 0.0
                            ? vvt::linalg::solve_discrete_lyapunov(d.closed_loop_a, noise).x
                            : vvt::linalg::solve_continuous_lyapunov(d.closed_loop_a, noise).x;
  EXPECT_LT(relative_difference(d.closed_loop_covariance, full), 1e-9);
  EXPECT_LT(d.covariance_residual, 1e-11);
  expect_same_spectrum(d.closed_loop_poles, d.closed_loop_a.eigenvalues(), 1e-7);
}

TEST(LqgFastPath, CovarianceShortcutSolvesTheFullClosedLoopEquation) {
  for (OccVariant v : {OccVariant::single, OccVariant::integrator, OccVariant::dual_input}) {
    const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), v);
    const int nu = static_cast<int>(p.b.cols());
    check_against_full_equation(p, paper_weights(0.2, nu, static_cast<int>(p.dp.cols())));
    const LqgPlant pd = occ_design_plant(vvt::lti::c2d(vvt::testing::paper_eq27_plant(), 0.005), v);
    check_against_full_equation(pd, paper_weights(0.2, nu, static_cast<int>(pd.dp.cols())));
  }
}

TEST(LqgFastPath, GivenFilterAndWarmGainMatchColdDesign) {
  for (bool discrete : {false, true}) {
    const auto g = discrete ? vvt::lti::c2d(vvt::testing::paper_eq27_plant(), 0.005)
                            : vvt::testing::paper_eq27_plant();
    const LqgPlant p = occ_design_plant(g, OccVariant::integrator);
    const LqgWeights w0 = paper_weights(0.05, 1, 1), w1 = paper_weights(0.065, 1, 1);
    const LqgFilter filter = design_lqg_filter(p, w1);
    const LqgDesign previous = design_lqg(p, w0);
    const LqgDesign cold = design_lqg(p, w1);
    const LqgDesign warm = design_lqg(p, w1, filter, -previous.g);
    EXPECT_LT(relative_difference(warm.k, cold.k), 1e-10);
    EXPECT_LT(relative_difference(warm.g, cold.g), 1e-10);
    EXPECT_LT(relative_difference(warm.y, cold.y), 1e-10);
    EXPECT_LT(relative_difference(warm.u, cold.u), 1e-10);
    EXPECT_LT(warm.control_residual, 1e-12);
    // A destabilising warm gain falls back to the cold solve.
    const LqgDesign fallback = design_lqg(p, w1, filter, previous.g);
    EXPECT_LT(relative_difference(fallback.k, cold.k), 1e-12);
  }
}

TEST(LqgFastPath, RejectsFilterOfAnotherPlant) {
  const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::single);
  const LqgPlant pi = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::integrator);
  const LqgFilter other = design_lqg_filter(pi, paper_weights(1.0, 1, 1));
  EXPECT_THROW(design_lqg(p, paper_weights(1.0, 1, 1), other, MatrixXd()), vvt::InvalidArgument);
}

// The OCC iteration (warm-started) records the same Y sequence as cold designs at the recorded q.
TEST(LqgFastPath, OccIterationsEqualColdDesignsAtTheRecordedWeights) {
  const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::dual_input);
  const LqgWeights w = paper_weights(1.0, 2, 2);
  const OccResult r = design_occ(p, w, VectorXd::Constant(1, 200.0));
  ASSERT_GT(r.iterations.size(), 5u);
  for (const auto& it : r.iterations) {
    LqgWeights wi = w;
    wi.q = it.q.asDiagonal();
    const LqgDesign cold = design_lqg(p, wi);
    EXPECT_LT(relative_difference(it.y, cold.y), 1e-10);
    EXPECT_LT(relative_difference(it.u, cold.u), 1e-10);
  }
  EXPECT_NEAR(r.lqg.y(0, 0) / 200.0, 1.0, 1e-6);
}

}  // namespace
