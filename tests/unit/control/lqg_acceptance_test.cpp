// The LQG driver checks its kernels' diagnostics (SLICOT's rule): a Riccati or covariance solution
// whose relative residual is above the documented limit is an InaccurateSolution, not a design.
// The cases are real ones where the cold solver's answer is poor: a 20-state plant with a very
// cheap control weight (R = 1e-6), where the Hamiltonian sign iteration loses half its digits.

#include <gtest/gtest.h>

#include "paper_plants.hpp"
#include "vvt/control/lqg.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/error.hpp"
#include "vvt/linalg/lyapunov.hpp"
#include "vvt/linalg/riccati.hpp"
#include "vvt/portable_random.hpp"

namespace {

using Eigen::MatrixXd;
using namespace vvt::control;

MatrixXd random_matrix(vvt::PortableRandom& g, Eigen::Index rows, Eigen::Index cols) {
  MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = g.uniform(-1.0, 1.0);
  return m;
}

struct CheapControlCase {
  LqgPlant plant;
  LqgWeights weights;
};

// State weight I, two inputs with R = 1e-6 I; the filter side is benign (V = 1, Wp = I).
CheapControlCase cheap_control(Eigen::Index n, std::uint64_t seed) {
  vvt::PortableRandom g(seed);
  CheapControlCase c;
  c.plant.a = random_matrix(g, n, n);
  c.plant.b = random_matrix(g, n, 2);
  c.plant.cy = MatrixXd::Identity(n, n);
  c.plant.m = random_matrix(g, 1, n);
  c.plant.dp = MatrixXd::Identity(n, n);
  c.weights.q = MatrixXd::Identity(n, n);
  c.weights.r = 1e-6 * MatrixXd::Identity(2, 2);
  c.weights.wp = MatrixXd::Identity(n, n);
  c.weights.v = MatrixXd::Identity(1, 1);
  return c;
}

TEST(LqgAcceptance, ARiccatiSolutionAboveTheResidualLimitIsAnErrorNotADesign) {
  const CheapControlCase c = cheap_control(20, 1);
  // The kernel's own diagnostics say its answer is poor (this is what the driver must read).
  const vvt::linalg::RiccatiSolution s = vvt::linalg::solve_care(
      c.plant.a, c.plant.b, c.plant.cy.transpose() * c.weights.q * c.plant.cy, c.weights.r);
  ASSERT_GT(s.residual, kRiccatiResidualLimit);
  try {
    (void)design_lqg(c.plant, c.weights);
    FAIL() << "a control Riccati residual of " << s.residual << " was accepted";
  } catch (const vvt::InaccurateSolution& e) {
    EXPECT_EQ(e.quantity(), "control Riccati equation");
    EXPECT_GT(e.residual(), e.limit());
    EXPECT_EQ(e.limit(), kRiccatiResidualLimit);
    EXPECT_NE(std::string(e.what()).find("residual"), std::string::npos) << e.what();
  }
}

TEST(LqgAcceptance, ARefinementStepThatCannotBeSolvedDoesNotAbortTheRiccatiSolve) {
  // A 40-state cheap-control CARE: the sign iteration converges, but the closed loop it gives has
  // so large a norm that the Newton step's Lyapunov equation is refused as near-singular. That
  // used to abort the whole solve with a Lyapunov message that blamed the plant; now the solver
  // returns what it reached, and the driver reports the inaccuracy.
  const CheapControlCase c = cheap_control(40, 2);
  vvt::linalg::RiccatiSolution s;
  ASSERT_NO_THROW(
      s = vvt::linalg::solve_care(c.plant.a, c.plant.b, MatrixXd::Identity(40, 40), c.weights.r));
  EXPECT_TRUE(s.x.allFinite());
  EXPECT_GT(s.condition_estimate, 1e10);
  EXPECT_THROW((void)design_lqg(c.plant, c.weights), vvt::InaccurateSolution);
}

TEST(LqgAcceptance, ThePapersDesignsPassTheChecksWithResidualsAtRoundingLevel) {
  for (const OccVariant v : {OccVariant::single, OccVariant::integrator, OccVariant::dual_input}) {
    OccDesignSpec spec;
    spec.variant = v;
    spec.ybar = v == OccVariant::single ? 50.0 : v == OccVariant::integrator ? 10.0 : 200.0;
    if (v == OccVariant::dual_input) spec.r = Eigen::Vector2d(1.0, 20.0);
    const Controller k = design_occ_controller(vvt::testing::paper_eq27_plant(), spec);
    ASSERT_TRUE(k.design.diagnostics.has_value()) << to_string(v);
    const LqgDiagnostics& d = *k.design.diagnostics;
    EXPECT_LT(d.control_residual, 1e-13) << to_string(v);
    EXPECT_LT(d.filter_residual, 1e-13) << to_string(v);
    EXPECT_LT(d.covariance_residual, 1e-13) << to_string(v);
    EXPECT_GE(d.control_condition, 1.0) << to_string(v);
    EXPECT_GE(d.filter_condition, 1.0) << to_string(v);
  }
}

TEST(LyapunovResidual, IsRelativeToTheTermsOfTheEquationNotToQAlone) {
  // A highly non-normal, well-posed equation (eigenvalues -1, -2, -3) with ||X|| ~ 1e8. Bartels-
  // Stewart is residual-stable (||residual|| <~ c eps ||A|| ||X||), but the old normalisation by
  // max(1, ||Q||) read 8e-7 here, above any sensible acceptance limit, and refused a good solve.
  MatrixXd a(3, 3);
  a << -1, 1e4, 0, 0, -2, 1e4, 0, 0, -3;
  for (const double scale : {1.0, 1e-6, 1e6}) {
    const vvt::linalg::LyapunovSolution s =
        vvt::linalg::solve_continuous_lyapunov(a, scale * MatrixXd::Identity(3, 3));
    // Three decades inside the limit, at every scale of the data.
    EXPECT_LT(s.residual, 1e-3 * vvt::linalg::kLyapunovResidualLimit) << "scale " << scale;
    const double old_definition =
        (a * s.x + s.x * a.transpose() + scale * MatrixXd::Identity(3, 3)).norm() /
        std::max(1.0, scale * std::sqrt(3.0));
    if (scale == 1.0) {
      EXPECT_GT(old_definition, vvt::linalg::kLyapunovResidualLimit);
    }
  }
}

}  // namespace
