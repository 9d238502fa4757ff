// The real-time loop tick: saturation, operating-point offset, bumpless switching, the fallback
// guard to the baseline PI, and the plans the runner executes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vvt/control/occ_design.hpp"
#include "vvt/control/pi_controller.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/state_space.hpp"
#include "vvt/sim/control_loop.hpp"
#include "vvt/sim/experiment_plan.hpp"
#include "vvt/sim/experiment_runner.hpp"

namespace vvt::sim {
namespace {

lti::StateSpace gain(double k, double ts = 0.005) {
  return lti::static_gain(Eigen::MatrixXd::Constant(1, 1, k), ts);
}

TEST(ControlLoop, ProportionalTickAddsOffsetAndSaturates) {
  ControlLoop loop(gain(0.1));
  EXPECT_DOUBLE_EQ(loop.tick(14.0, 14.0), 2.5);
  EXPECT_DOUBLE_EQ(loop.tick(20.0, 14.0), 2.5 + 0.6);
  EXPECT_DOUBLE_EQ(loop.tick(100.0, 0.0), 5.0);
  EXPECT_DOUBLE_EQ(loop.tick(-100.0, 0.0), 0.0);
  EXPECT_FALSE(loop.fallback_active());
}

TEST(ControlLoop, BaselinePiMatchesEq26) {
  const auto pi = control::pi_controller(0.2, 0.1, 0.005);
  ControlLoop loop(pi);
  // Tustin PI: first tick Kp e + Ki T/2 e, then the integral grows by Ki T e per tick.
  const double first = loop.tick(1.0, 0.0);
  EXPECT_NEAR(first, 2.5 + 0.2 + 0.1 * 0.0025, 1e-12);
  const double second = loop.tick(1.0, 0.0);
  EXPECT_NEAR(second - first, 0.1 * 0.005, 1e-12);
}

TEST(ControlLoop, RejectsControllerAtAnotherPeriod) {
  EXPECT_THROW(ControlLoop(gain(0.1, 0.01)), InvalidArgument);
  ControlLoopOptions bad;
  bad.saturation_limit_s = 0.0;
  EXPECT_THROW(ControlLoop(gain(0.1), bad), InvalidArgument);
}

TEST(ControlLoop, FallsBackToPiWhenOutputIsNotFinite) {
  // An unstable controller x+ = 10 x + e overflows to inf, then NaN.
  lti::StateSpace unstable;
  unstable.a = Eigen::MatrixXd::Constant(1, 1, 1e150);
  unstable.b = Eigen::MatrixXd::Ones(1, 1);
  unstable.c = Eigen::MatrixXd::Ones(1, 1);
  unstable.d = Eigen::MatrixXd::Zero(1, 1);
  unstable.ts = 0.005;
  ControlLoopOptions options;
  options.saturation_limit_s = 100.0;
  ControlLoop loop(unstable, options);
  double u = 0.0;
  for (int k = 0; k < 10; ++k) {
    u = loop.tick(1.0, 0.0);
    ASSERT_TRUE(std::isfinite(u));
    ASSERT_GE(u, 0.0);
    ASSERT_LE(u, 5.0);
  }
  EXPECT_TRUE(loop.fallback_active());
  EXPECT_EQ(loop.fallback_reason(), FallbackReason::non_finite_output);
  ASSERT_TRUE(loop.fallback_tick().has_value());
  EXPECT_LT(*loop.fallback_tick(), 10);
}

TEST(ControlLoop, FallsBackWhenSaturatedTooLong) {
  ControlLoopOptions options;
  options.saturation_limit_s = 0.1;  // 20 ticks
  ControlLoop loop(gain(10.0), options);
  for (int k = 0; k < 20; ++k) loop.tick(10.0, 0.0);
  EXPECT_FALSE(loop.fallback_active());
  loop.tick(10.0, 0.0);
  EXPECT_TRUE(loop.fallback_active());
  EXPECT_EQ(loop.fallback_reason(), FallbackReason::saturated_too_long);
  EXPECT_EQ(to_string(loop.fallback_reason()), "saturated_too_long");
}

// The measurement guard: each bad measurement hands the loop to the PI on the tick it is seen,
// and the PI then runs on the last good measurement instead of the bad one.
TEST(ControlLoop, NonFiniteMeasurementFallsBackWithinOneTick) {
  ControlLoop loop(gain(0.1));
  loop.tick(14.0, 12.0);
  const double u = loop.tick(14.0, std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(loop.fallback_active());
  EXPECT_EQ(loop.fallback_reason(), FallbackReason::measurement_non_finite);
  EXPECT_EQ(loop.fallback_tick(), 1);
  EXPECT_TRUE(std::isfinite(u));
  // The PI starts bumpless from the last command and sees the last good error (2 deg).
  const double pi_first = 2.5 + 0.1 * 2.0 + 0.2 * 2.0 + 0.1 * 0.0025 * 2.0;
  EXPECT_NEAR(u, pi_first, 1e-9);
  EXPECT_EQ(loop.measurement_fault(), FallbackReason::measurement_non_finite);
  loop.tick(14.0, 13.0);
  EXPECT_EQ(loop.measurement_fault(), FallbackReason::none);
  EXPECT_EQ(loop.fallback_reason(), FallbackReason::measurement_non_finite);  // sticky
}

TEST(ControlLoop, OutOfTravelMeasurementFallsBack) {
  ControlLoopOptions options;
  options.measurement_min_deg = -2.0;
  options.measurement_max_deg = 32.0;
  ControlLoop loop(gain(0.1), options);
  loop.tick(14.0, 31.5);
  EXPECT_FALSE(loop.fallback_active());
  loop.tick(14.0, 40.0);
  EXPECT_EQ(loop.fallback_reason(), FallbackReason::measurement_out_of_range);
  EXPECT_EQ(to_string(loop.fallback_reason()), "measurement_out_of_range");
}

TEST(ControlLoop, StaleMeasurementFallsBackAfterTheLimit) {
  ControlLoopOptions options;
  options.stale_limit_s = 0.06;  // 12 ticks
  ControlLoop loop(gain(0.1), options);
  for (long age = 0; age <= 12; ++age) loop.tick(14.0, 14.0, age);
  EXPECT_FALSE(loop.fallback_active());
  loop.tick(14.0, 14.0, 13);
  EXPECT_EQ(loop.fallback_reason(), FallbackReason::measurement_stale);
  EXPECT_EQ(loop.fallback_tick(), 13);
}

TEST(ControlLoop, RejectsAnEmptyMeasurementRange) {
  ControlLoopOptions options;
  options.measurement_min_deg = 10.0;
  options.measurement_max_deg = 10.0;
  EXPECT_THROW(ControlLoop(gain(0.1), options), InvalidArgument);
  options.measurement_max_deg = 30.0;
  options.stale_limit_s = -1.0;
  EXPECT_THROW(ControlLoop(gain(0.1), options), InvalidArgument);
}

TEST(ControlLoop, SwitchingToAnIntegratingControllerIsBumpless) {
  ControlLoop loop(gain(0.1));
  const double before = loop.tick(17.0, 14.0);  // 2.8 V
  loop.switch_controller(control::pi_controller(0.2, 0.1, 0.005));
  // With zero error the new controller holds the previous command exactly.
  EXPECT_NEAR(loop.tick(14.0, 14.0), before, 1e-12);
  EXPECT_NEAR(loop.tick(14.0, 14.0), before, 1e-12);
}

TEST(ControlLoop, ClearsFallbackOnSwitch) {
  ControlLoopOptions options;
  options.saturation_limit_s = 0.005;
  ControlLoop loop(gain(10.0), options);
  for (int k = 0; k < 5; ++k) loop.tick(10.0, 0.0);
  ASSERT_TRUE(loop.fallback_active());
  loop.switch_controller(control::pi_controller(0.2, 0.1, 0.005));
  EXPECT_FALSE(loop.fallback_active());
}

// A plan is refused at once for a PRBS order the generator has no taps for (it used to pass
// validation and fail only when it ran).
TEST(ExperimentPlan, RefusesPrbsOrdersWithoutTaps) {
  ExperimentPlan plan;
  for (int order : {5, 17, 20}) {
    PrbsIdPlan p;
    p.prbs_order = order;
    plan.kind = p;
    EXPECT_THROW(validate(plan), InvalidArgument) << order;
  }
  for (int order : {6, 16}) {
    PrbsIdPlan p;
    p.prbs_order = order;
    plan.kind = p;
    EXPECT_NO_THROW(validate(plan)) << order;
  }
}

TEST(ExperimentPlan, LengthsAndSchedules) {
  ExperimentPlan prbs;
  prbs.kind = PrbsIdPlan{};
  EXPECT_EQ(recorded_ticks(prbs, 0.005), 2L * 8191);  // one inverse period: 81.91 s
  const Eigen::VectorXd r = plan_schedule(prbs, 0.005);
  EXPECT_NEAR(r.mean(), 14.0, 1e-12);  // inverse PRBS: zero mean over a period
  EXPECT_DOUBLE_EQ(r.maxCoeff(), 26.0);
  EXPECT_DOUBLE_EQ(r.minCoeff(), 2.0);
  prbs.duration_s = 81.88;
  EXPECT_EQ(recorded_ticks(prbs, 0.005), 16376);

  ExperimentPlan steps;
  StepTestPlan s;
  s.controller = control::pi_controller(0.2, 0.1, 0.005);
  s.steps_deg = {0.0, 20.0, 0.0};
  s.hold_s = 3.0;
  steps.kind = s;
  const Eigen::VectorXd ref = plan_schedule(steps, 0.005);
  ASSERT_EQ(ref.size(), 1800);
  EXPECT_EQ(ref(599), 0.0);
  EXPECT_EQ(ref(600), 20.0);
  EXPECT_EQ(ref(1200), 0.0);

  ExperimentPlan open;
  open.kind = OpenLoopPlan{.volts = {0.0, 5.0}, .switch_times_s = {1.0}, .duration_s = 2.0};
  const Eigen::VectorXd v = plan_schedule(open, 0.005);
  EXPECT_EQ(v(199), 0.0);
  EXPECT_EQ(v(200), 5.0);
  EXPECT_EQ(plan_name(open), "open_loop");
}

TEST(ExperimentPlan, RejectsBadPlans) {
  ExperimentPlan plan;
  plan.kind = PrbsIdPlan{.kp = -0.1};
  EXPECT_THROW(validate(plan), InvalidArgument);
  plan.kind = PrbsIdPlan{.prbs_order = 1};
  EXPECT_THROW(validate(plan), InvalidArgument);
  plan.kind = OpenLoopPlan{.volts = {0.0, 5.0}, .switch_times_s = {}, .duration_s = 2.0};
  EXPECT_THROW(validate(plan), InvalidArgument);
  plan.kind =
      OpenLoopPlan{.volts = {0.0, 5.0, 0.0}, .switch_times_s = {2.0, 1.0}, .duration_s = 3.0};
  EXPECT_THROW(validate(plan), InvalidArgument);
  plan.kind = StepTestPlan{};  // no discrete controller
  EXPECT_THROW(validate(plan), InvalidArgument);
  plan.kind = PrbsIdPlan{};
  plan.duration_s = -1.0;
  EXPECT_THROW(validate(plan), InvalidArgument);
}

TEST(ExperimentRunner, PrbsRecordIsValidMultirate) {
  ExperimentPlan plan;
  plan.kind = PrbsIdPlan{.prbs_order = 9, .settle_s = 1.0};
  SimulationSetup setup;
  setup.operating_point.rpm = 1000.0;
  const auto result = run_experiment(plan, setup);
  EXPECT_NO_THROW(ident::validate(result.record));
  EXPECT_EQ(result.record.r.size(), 2 * 511);
  // 30 ms cam period at 1000 rpm over 5.11 s.
  EXPECT_NEAR(static_cast<double>(result.record.y.size()), 5.11 / 0.03, 2.0);
  ASSERT_TRUE(result.kp.has_value());
  EXPECT_DOUBLE_EQ(*result.kp, 0.1);
  for (Eigen::Index k = 0; k < result.record.u.size(); ++k) {
    ASSERT_GE(result.record.u(k), 0.0);
    ASSERT_LE(result.record.u(k), 5.0);
  }
  EXPECT_EQ(result.fallback, FallbackReason::none);
}

TEST(ExperimentRunner, RejectsPeriodNotAMultipleOfTheInternalStep) {
  ExperimentPlan plan;
  plan.kind = OpenLoopPlan{};
  SimulationSetup setup;
  setup.period_s = 0.0051;
  EXPECT_THROW(run_experiment(plan, setup), InvalidArgument);
}

}  // namespace
}  // namespace vvt::sim
