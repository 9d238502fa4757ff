// Acceptance (issue 3): OCC designs made on models identified from a simulated closed-loop PRBS
// experiment on the Eq. 25 plant are stable in closed loop with the true plant, continuous and
// sampled at 5 ms. (Lives in test_sim because that binary links both ident and control.)

#include <iostream>

#include <gtest/gtest.h>

#include "reference_data.hpp"
#include "vvt/control/loop_analysis.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/ident/identify.hpp"
#include "vvt/ident/synthetic_experiment.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace {

using namespace vvt::control;

TEST(ControlOnIdentifiedModels, DesignsStabiliseTheTruePlant) {
  const auto g_tf = vvt::testing::paper_model("G_nominal_eq25");
  const vvt::lti::StateSpace truth =
      vvt::lti::to_state_space(vvt::lti::TransferFunction{g_tf.num, g_tf.den, 0.0});
  const vvt::lti::StateSpace truth_5ms = vvt::lti::c2d(truth, 0.005);

  vvt::ident::SyntheticExperimentOptions
      eo;  // paper bench: 5 ms, N = 4, kp = 0.1, 1 deg resolution
  const auto experiment = vvt::ident::simulate_prbs_experiment(truth, eo);
  vvt::ident::IdentifyOptions io;
  io.kp = eo.kp;
  io.order = 2;
  const auto id = vvt::ident::identify(experiment.record, io);

  struct Case {
    OccVariant v;
    double ybar_continuous, ybar_discrete;
  };
  for (const Case& c :
       {Case{OccVariant::single, 50.0, 3.0}, Case{OccVariant::integrator, 10.0, 10.0},
        Case{OccVariant::dual_input, 200.0, 200.0}}) {
    OccDesignSpec s;
    s.variant = c.v;
    s.ybar = c.ybar_continuous;
    const Controller on_continuous = design_occ_controller(id.open_loop_continuous, s);
    EXPECT_TRUE(analyze_loop(truth, on_continuous.continuous.value()).stable) << to_string(c.v);
    EXPECT_TRUE(analyze_loop(truth_5ms, on_continuous.discrete).stable) << to_string(c.v);
    s.ybar = c.ybar_discrete;
    const Controller on_discrete = design_occ_controller(id.open_loop, s);
    EXPECT_EQ(on_discrete.design.domain, "discrete");
    EXPECT_TRUE(analyze_loop(truth_5ms, on_discrete.discrete).stable) << to_string(c.v);
    const LoopAnalysis a = analyze_loop(truth, on_continuous.continuous.value());
    std::cout << to_string(c.v) << " on the identified model: q = " << on_continuous.design.q(0)
              << ", true-plant PM " << a.phase_margin_deg << " deg, GM " << a.gain_margin_db
              << " dB\n";
  }
}

}  // namespace
