// OccOptions::stop_requested: asked before every LQG solve, it stops the iteration and the
// bracketing solve with vvt::Cancelled, which no numerical fallback swallows; a callback that
// never says stop changes nothing.

#include <gtest/gtest.h>

#include "paper_plants.hpp"
#include "vvt/control/occ.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/error.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using namespace vvt::control;

LqgWeights single_weights() {
  LqgWeights w;
  w.q = MatrixXd::Zero(1, 1);
  w.r = MatrixXd::Identity(1, 1);
  w.wp = MatrixXd::Identity(1, 1);
  w.v = MatrixXd::Constant(1, 1, 0.01);
  return w;
}

TEST(OccStop, TheIterationStopsAtTheSolveWhereItIsAskedTo) {
  const LqgPlant p = occ_design_plant(vvt::testing::paper_eq27_plant(), OccVariant::single);
  const VectorXd ybar = VectorXd::Constant(1, 50.0);
  OccOptions o;
  o.update = OccUpdate::fixed;  // hundreds of solves: room to stop in the middle
  const OccResult whole = design_occ(p, single_weights(), ybar, o);
  ASSERT_GT(whole.iterations.size(), 10u);

  int asked = 0;
  o.stop_requested = [&] { return ++asked > 5; };
  try {
    design_occ(p, single_weights(), ybar, o);
    FAIL() << "the design ran to its end";
  } catch (const vvt::Cancelled& e) {
    EXPECT_EQ(asked, 6) << "asked once per LQG solve, and no solve after the stop";
    EXPECT_NE(std::string(e.what()).find("after 5 LQG designs"), std::string::npos) << e.what();
  }

  asked = 0;
  o.stop_requested = [&] { return ++asked > 3; };
  EXPECT_THROW(design_occ_bracketing(p, single_weights(), 50.0, o), vvt::Cancelled);
  EXPECT_EQ(asked, 4);

  o.stop_requested = [] { return false; };
  const OccResult same = design_occ(p, single_weights(), ybar, o);
  EXPECT_EQ(same.iterations.size(), whole.iterations.size());
  EXPECT_EQ(same.q(0), whole.q(0));
}

TEST(OccStop, TheControllerDesignPassesTheCallbackThrough) {
  OccDesignSpec spec;
  spec.variant = OccVariant::dual_input;
  spec.r = VectorXd(Eigen::Vector2d(1, 20));
  spec.ybar = 200.0;
  spec.options.update = OccUpdate::fixed;
  spec.options.stop_requested = [] { return true; };
  EXPECT_THROW(design_occ_controller(vvt::testing::paper_eq27_plant(), spec), vvt::Cancelled);
}

}  // namespace
