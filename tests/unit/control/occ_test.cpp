// LQG covariance against the separation shortcut (§5.3), the OCC iteration against bracketing,
// monotone cost in Ybar, inactive and infeasible constraints, the discrete design.

#include "vvt/control/occ.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "paper_plants.hpp"
#include "random_systems.hpp"
#include "vvt/control/loop_analysis.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/linalg/lyapunov.hpp"
#include "vvt/lti/discretize.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using namespace vvt::control;

LqgWeights weights(double q, int nu = 1, int nw = 1) {
  LqgWeights w;
  w.q = MatrixXd::Constant(1, 1, q);
  w.r = MatrixXd::Identity(nu, nu);
  w.wp = MatrixXd::Identity(nw, nw);
  w.v = MatrixXd::Constant(1, 1, 0.01);
  return w;
}

TEST(Lqg, ContinuousCovarianceMatchesSeparationShortcut) {
  const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::single);
  const LqgDesign d = design_lqg(p, weights(0.21));
  // (A + B G) Xh + Xh (A + B G)' + F V F' = 0, Y = Cy (Xh + P) Cy', U = G Xh G'.
  const MatrixXd xh =
      vvt::linalg::solve_continuous_lyapunov(p.a + p.b * d.g, d.f * 0.01 * d.f.transpose()).x;
  EXPECT_NEAR(d.y(0, 0), (p.cy * (xh + d.p) * p.cy.transpose())(0, 0), 1e-9 * d.y(0, 0));
  EXPECT_NEAR(d.u(0, 0), (d.g * xh * d.g.transpose())(0, 0), 1e-9 * d.u(0, 0));
  EXPECT_LT(d.control_residual, 1e-12);
  EXPECT_LT(d.filter_residual, 1e-12);
  EXPECT_LT(d.closed_loop_poles.real().maxCoeff(), 0.0);
}

TEST(Lqg, DiscreteCovarianceMatchesSeparationShortcut) {
  const auto gd = vvt::lti::c2d(vvt::testing::paper_eq27_plant(), 0.005);
  const LqgPlant p = occ_design_plant(gd, OccVariant::single);
  const LqgDesign d = design_lqg(p, weights(0.3));
  // Predictor form: Xh = (A+BG) Xh (A+BG)' + F (M P M' + V) F'.
  const MatrixXd s = p.m * d.p * p.m.transpose() + MatrixXd::Constant(1, 1, 0.01);
  const MatrixXd xh =
      vvt::linalg::solve_discrete_lyapunov(p.a + p.b * d.g, d.f * s * d.f.transpose()).x;
  EXPECT_NEAR(d.y(0, 0), (p.cy * (xh + d.p) * p.cy.transpose())(0, 0), 1e-8 * d.y(0, 0));
  EXPECT_NEAR(d.u(0, 0), (d.g * xh * d.g.transpose())(0, 0), 1e-8 * d.u(0, 0));
  EXPECT_LT(d.closed_loop_poles.cwiseAbs().maxCoeff(), 1.0);
}

TEST(Lqg, RefusesUndetectableMeasurement) {
  LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::single);
  p.a(0, 0) = 1.0;  // make the plant unstable ...
  p.a(0, 1) = 0.0;
  p.a(1, 0) = 0.0;
  p.m = MatrixXd::Zero(1, 2);
  p.m(0, 1) = 1.0;  // ... with the unstable mode invisible to the measurement
  p.cy = p.m;
  EXPECT_THROW(design_lqg(p, weights(1.0)), vvt::NumericalError);
  LqgPlant bad = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::single);
  bad.m = MatrixXd::Zero(1, 3);
  EXPECT_THROW(design_lqg(bad, weights(1.0)), vvt::InvalidArgument);
}

// The paper's three designs (Eqs. 29-31): variant, Ybar and control weights.
struct PaperCase {
  OccVariant v;
  double ybar;
  VectorXd r;
};

std::vector<PaperCase> paper_cases() {
  return {{OccVariant::single, 50.0, VectorXd::Ones(1)},
          {OccVariant::integrator, 10.0, VectorXd::Ones(1)},
          {OccVariant::dual_input, 200.0, VectorXd(Eigen::Vector2d(1, 20))}};
}

TEST(Occ, IterationAndBracketingAgreeOnAllVariants) {
  for (const PaperCase& c : paper_cases()) {
    const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), c.v);
    LqgWeights w = weights(0.0, static_cast<int>(c.r.size()), static_cast<int>(c.r.size()));
    w.r = c.r.asDiagonal();
    for (double alpha : {0.5, 1.0, 2.0}) {
      OccOptions o;
      o.alpha = alpha;
      o.update = OccUpdate::fixed;
      const OccResult it = design_occ(p, w, VectorXd::Constant(1, c.ybar), o);
      EXPECT_EQ(it.method, DesignMethod::iteration);
      EXPECT_LT(std::abs(it.lqg.y(0, 0) / c.ybar - 1.0), 1e-6);
      const OccResult br = design_occ_bracketing(p, w, c.ybar, o);
      EXPECT_EQ(br.method, DesignMethod::bracketing);
      EXPECT_NEAR(it.q(0) / br.q(0), 1.0, 1e-6) << to_string(c.v) << " alpha " << alpha;
      EXPECT_NEAR(it.lqg.cost / br.lqg.cost, 1.0, 1e-6);
      EXPECT_EQ(it.iterations.size() >= 2, true);
      std::cout << to_string(c.v) << " alpha " << alpha << ": " << it.iterations.size()
                << " iterations, bracketing " << br.iterations.size()
                << " evaluations, q = " << it.q(0) << "\n";
    }
  }
}

// The secant update reaches the same design as the paper's fixed-exponent iteration and the
// bracketing solve, in far fewer LQG solves.
TEST(Occ, SecantUpdateAgreesWithFixedIterationInFewerSolves) {
  for (const PaperCase& c : paper_cases()) {
    const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), c.v);
    LqgWeights w = weights(0.0, static_cast<int>(c.r.size()), static_cast<int>(c.r.size()));
    w.r = c.r.asDiagonal();
    OccOptions fixed;
    fixed.update = OccUpdate::fixed;
    const OccResult f = design_occ(p, w, VectorXd::Constant(1, c.ybar), fixed);
    const OccResult s = design_occ(p, w, VectorXd::Constant(1, c.ybar));  // secant: the default
    EXPECT_LT(std::abs(s.lqg.y(0, 0) / c.ybar - 1.0), 1e-9) << to_string(c.v);
    EXPECT_NEAR(s.q(0) / f.q(0), 1.0, 1e-6) << to_string(c.v);
    EXPECT_NEAR(s.lqg.cost / f.lqg.cost, 1.0, 1e-6) << to_string(c.v);
    EXPECT_LE(s.iterations.size(), 12u) << to_string(c.v);
    EXPECT_LT(s.iterations.size(), f.iterations.size()) << to_string(c.v);
    // The first step is the paper's q <- q (Y / Ybar)^alpha.
    ASSERT_GE(s.iterations.size(), 2u);
    EXPECT_NEAR(s.iterations[1].q(0), s.iterations[0].q(0) * s.iterations[0].y(0, 0) / c.ybar,
                1e-12 * s.iterations[0].q(0));
    std::cout << to_string(c.v) << ": secant " << s.iterations.size() << " solves, fixed alpha=1 "
              << f.iterations.size() << "\n";
  }
}

// Random stable plants up to 8th order (the benchmark's cases and more seeds): the secant update
// and the bracketing solve find the same weight, and the secant needs only a few solves.
TEST(Occ, SecantUpdateAgreesWithBracketingOnRandomPlants) {
  int feasible = 0;
  for (int n : {2, 4, 8}) {
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const auto g = vvt::test::random_stable_plant(n, seed + 7u * static_cast<unsigned>(n));
      const double open_loop =
          (g.c * vvt::linalg::solve_continuous_lyapunov(g.a, g.b * g.b.transpose()).x *
           g.c.transpose())(0, 0);
      const double ybar = 0.5 * open_loop;
      const LqgPlant p = occ_design_plant(g, OccVariant::single);
      // Half the open-loop variance is out of reach for some plants (non-minimum-phase zeros):
      // then both solvers must say so.
      OccResult s, b;
      try {
        s = design_occ(p, weights(0.0), VectorXd::Constant(1, ybar));
      } catch (const OccInfeasible& e) {
        EXPECT_THROW(design_occ_bracketing(p, weights(0.0), ybar), OccInfeasible);
        EXPECT_GT(e.smallest_achievable(), ybar);
        continue;
      }
      ++feasible;
      b = design_occ_bracketing(p, weights(0.0), ybar);
      EXPECT_EQ(s.method, DesignMethod::iteration) << "n " << n << " seed " << seed;
      EXPECT_LT(std::abs(s.lqg.y(0, 0) / ybar - 1.0), 1e-9) << "n " << n << " seed " << seed;
      EXPECT_NEAR(s.q(0) / b.q(0), 1.0, 1e-6) << "n " << n << " seed " << seed;
      EXPECT_LE(s.iterations.size(), 15u) << "n " << n << " seed " << seed;
    }
  }
  EXPECT_GE(feasible, 10);
}

TEST(Occ, UpdateRuleNamesRoundTrip) {
  EXPECT_EQ(occ_update_from_string("fixed"), OccUpdate::fixed);
  EXPECT_EQ(occ_update_from_string("secant"), OccUpdate::secant);
  EXPECT_EQ(to_string(OccUpdate::fixed), "fixed");
  EXPECT_THROW(occ_update_from_string("newton"), vvt::InvalidArgument);
}

TEST(Occ, IterationRecordsEveryStep) {
  const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::single);
  OccOptions fixed;
  fixed.update = OccUpdate::fixed;
  const OccResult r = design_occ(p, weights(0.0), VectorXd::Constant(1, 50.0), fixed);
  EXPECT_NEAR(r.iterations.front().q(0), 1.0 / 50.0, 1e-15);  // q0 = 1 / Ybar
  // q_{k+1} = q_k (Y_k / Ybar)^alpha, alpha = 1.
  for (size_t k = 0; k + 1 < r.iterations.size(); ++k) {
    const auto& a = r.iterations[k];
    EXPECT_NEAR(r.iterations[k + 1].q(0), a.q(0) * a.y(0, 0) / 50.0, 1e-12 * a.q(0));
  }
  EXPECT_EQ(r.iterations.back().q(0), r.q(0));
}

TEST(Occ, CostDecreasesMonotonicallyInYbar) {
  for (OccVariant v : {OccVariant::single, OccVariant::integrator}) {
    const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), v);
    double last_cost = std::numeric_limits<double>::infinity(), last_q = last_cost;
    for (double ybar : {8.0, 12.0, 20.0, 35.0, 50.0, 80.0, 150.0}) {
      if (v == OccVariant::single && ybar < 12.0) continue;
      const OccResult r = design_occ(p, weights(0.0), VectorXd::Constant(1, ybar));
      EXPECT_LT(r.lqg.cost, last_cost) << to_string(v) << " Ybar " << ybar;
      EXPECT_LT(r.q(0), last_q);
      last_cost = r.lqg.cost;
      last_q = r.q(0);
    }
  }
}

TEST(Occ, InactiveConstraintOnAStablePlant) {
  // The open-loop variance of the stable Eq. 27 plant driven by Wp = 1 is finite; a bound above it
  // is met with no control at all (q = 0, U = 0).
  const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::single);
  const double open_loop =
      (p.cy * vvt::linalg::solve_continuous_lyapunov(p.a, p.dp * p.dp.transpose()).x *
       p.cy.transpose())(0, 0);
  for (bool bracket : {false, true}) {
    const OccResult r = bracket
                            ? design_occ_bracketing(p, weights(0.0), 2.0 * open_loop)
                            : design_occ(p, weights(0.0), VectorXd::Constant(1, 2.0 * open_loop));
    EXPECT_EQ(r.verdict, DesignVerdict::inactive_constraint);
    EXPECT_EQ(r.q(0), 0.0);
    EXPECT_NEAR(r.lqg.y(0, 0), open_loop, 1e-9 * open_loop);
    EXPECT_NEAR(r.lqg.cost, 0.0, 1e-12);
  }
}

TEST(Occ, InfeasibleReportsSmallestAchievableVariance) {
  const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::single);
  for (bool bracket : {false, true}) {
    try {
      if (bracket) {
        design_occ_bracketing(p, weights(0.0), 0.5);
      } else {
        design_occ(p, weights(0.0), VectorXd::Constant(1, 0.5));
      }
      ADD_FAILURE() << "Ybar = 0.5 should be infeasible";
    } catch (const OccInfeasible& e) {
      EXPECT_GT(e.smallest_achievable(), 0.5);
      EXPECT_NE(std::string(e.what()).find("infeasible"), std::string::npos);
      // A bound 20 % above the reported minimum is feasible.
      const OccResult ok =
          design_occ(p, weights(0.0), VectorXd::Constant(1, 1.2 * e.smallest_achievable()));
      EXPECT_LT(std::abs(ok.lqg.y(0, 0) / (1.2 * e.smallest_achievable()) - 1.0), 1e-6);
      std::cout << "smallest achievable Y (" << (bracket ? "bracketing" : "iteration") << ") ~ "
                << e.smallest_achievable() << "\n";
    }
  }
}

TEST(Occ, RejectsBadArguments) {
  const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::single);
  EXPECT_THROW(design_occ(p, weights(0.0), VectorXd::Constant(1, -1.0)), vvt::InvalidArgument);
  EXPECT_THROW(design_occ(p, weights(0.0), VectorXd::Constant(2, 1.0)), vvt::InvalidArgument);
  OccOptions o;
  o.alpha = 0.0;
  EXPECT_THROW(design_occ(p, weights(0.0), VectorXd::Constant(1, 50.0), o), vvt::InvalidArgument);
  OccDesignSpec s;
  EXPECT_THROW(design_occ_controller(vvt::testing::paper_eq27_plant(), s),
               vvt::InvalidArgument);  // neither Ybar nor Q
  s.ybar = 50.0;
  s.r = Eigen::Vector2d(1, 20);  // two weights for single
  EXPECT_THROW(design_occ_controller(vvt::testing::paper_eq27_plant(), s), vvt::InvalidArgument);
  EXPECT_THROW(occ_variant_from_string("triple"), vvt::InvalidArgument);
}

TEST(OccDesign, DirectDiscreteDesignOnA5msModel) {
  const auto gd = vvt::lti::c2d(vvt::testing::paper_eq27_plant(), 0.005);
  for (OccVariant v : {OccVariant::single, OccVariant::integrator, OccVariant::dual_input}) {
    // Wp and V are per-sample covariances here, so the open-loop variance of the stable plant is
    // only ~6.6 deg^2: bound it below that to make the constraint active.
    OccDesignSpec s;
    s.variant = v;
    s.ybar = v == OccVariant::single ? 3.0 : (v == OccVariant::integrator ? 10.0 : 200.0);
    s.v = 0.01;
    const Controller c = design_occ_controller(gd, s);
    EXPECT_EQ(c.design.domain, "discrete");
    EXPECT_LT(std::abs(c.design.y(0, 0) / *s.ybar - 1.0), 1e-6)
        << to_string(v) << ": " << to_string(c.design.verdict) << " "
        << to_string(c.design.method.value()) << " q " << c.design.q(0) << " Y "
        << c.design.y(0, 0);
    EXPECT_DOUBLE_EQ(c.discrete.ts, 0.005);
    const LoopAnalysis a = analyze_loop(gd, c.discrete);
    EXPECT_TRUE(a.stable) << to_string(v);
    EXPECT_EQ(has_integral_action(c.discrete), v != OccVariant::single);
  }
}

TEST(OccDesign, TustinControllersStabiliseTheSampledPlant) {
  const auto gd = vvt::lti::c2d(vvt::testing::paper_eq27_plant(), 0.005);
  for (OccVariant v : {OccVariant::single, OccVariant::integrator, OccVariant::dual_input}) {
    OccDesignSpec s;
    s.variant = v;
    s.ybar = v == OccVariant::single ? 50.0 : (v == OccVariant::integrator ? 10.0 : 200.0);
    const Controller c = design_occ_controller(vvt::testing::paper_eq27_plant(), s);
    EXPECT_TRUE(analyze_loop(vvt::testing::paper_eq27_plant(), *c.continuous).stable);
    EXPECT_TRUE(analyze_loop(gd, c.discrete).stable) << to_string(v);
    validate(c);
  }
}

}  // namespace
