// Order-0 systems (static gains) through the whole toolkit: empty matrices are a classic source of
// out-of-bounds access, so these run under the sanitizers too.

#include <gtest/gtest.h>

#include "lti_test_support.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/lti/interconnect.hpp"
#include "vvt/lti/reduction.hpp"
#include "vvt/lti/simulate.hpp"

namespace vvt::lti {
namespace {

using namespace vvt::lti::testing;

TEST(StaticGain, ValidatesAndHasNoStates) {
  const StateSpace k = static_gain(mat({{2.0, 0.0}, {1.0, -1.0}}), 0.01);
  EXPECT_EQ(k.order(), 0);
  EXPECT_EQ(k.inputs(), 2);
  EXPECT_EQ(k.outputs(), 2);
  EXPECT_THROW(static_gain(Eigen::MatrixXd(0, 0)), InvalidArgument);
}

TEST(StaticGain, AnalysisAndSimulation) {
  const StateSpace k = static_gain(mat({{3.0}}), 0.01);
  EXPECT_EQ(poles(k).size(), 0);
  EXPECT_EQ(zeros(k).size(), 0);
  EXPECT_EQ(dc_gain(k), mat({{3.0}}));
  EXPECT_EQ(frequency_response_siso(k, 5.0), cd(3.0, 0.0));
  EXPECT_TRUE(is_stable(k));
  const Eigen::MatrixXd y = simulate(k, mat({{1.0}, {2.0}, {-1.0}}));
  EXPECT_EQ(y, mat({{3.0}, {6.0}, {-3.0}}));
  EXPECT_EQ(step_response(k, 0.01, 2), mat({{3.0}, {3.0}}));
  EXPECT_EQ(markov_parameters(k, 3)[2], mat({{0.0}}));
  EXPECT_EQ(to_transfer_function(k).num, vec({3.0}));
}

TEST(StaticGain, Interconnections) {
  const StateSpace k = static_gain(mat({{2.0}}));
  const StateSpace g = to_state_space({vec({1.0}), vec({1.0, 1.0}), 0.0});  // 1/(s+1)
  // 2/(s+1) in series; 2 + 1/(s+1) in parallel; closed loop 1/(s+3) with gain feedback.
  EXPECT_NEAR(dc_gain(series(k, g))(0, 0), 2.0, 1e-15);
  EXPECT_NEAR(dc_gain(series(g, k))(0, 0), 2.0, 1e-15);
  EXPECT_NEAR(dc_gain(parallel(k, g))(0, 0), 3.0, 1e-15);
  EXPECT_NEAR(dc_gain(feedback(g, k))(0, 0), 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(dc_gain(unity_feedback_loop(k, g))(0, 0), 2.0 / 3.0, 1e-15);
  const StateSpace both = feedback(k, static_gain(mat({{0.5}})), -1);  // 2 / (1 + 1)
  EXPECT_EQ(both.order(), 0);
  EXPECT_NEAR(both.d(0, 0), 1.0, 1e-15);
}

TEST(StaticGain, Reduction) {
  const StateSpace k = static_gain(mat({{2.0}}));
  EXPECT_THROW(remove_resonance(k, 1.0), InvalidArgument);
  const BalancedReduction r = balanced_truncation(k, 0);
  EXPECT_EQ(r.reduced.d, k.d);
  EXPECT_EQ(r.hankel_singular_values.size(), 0);
  EXPECT_EQ(r.error_bound, 0.0);
}

}  // namespace
}  // namespace vvt::lti
