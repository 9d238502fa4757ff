// The bench controller executor: linear recursion, saturation, anti-windup, bumpless start, no
// allocation per tick, and refusal of unusable controllers.

#include "vvt/control/controller_executor.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "vvt/error.hpp"

namespace {

using vvt::control::AntiWindup;
using vvt::control::ControllerExecutor;
using vvt::control::Limits;
using vvt::lti::StateSpace;

constexpr double kTs = 0.005;

// Tustin PI of Eq. 26, C(s) = 0.2 + 0.1/s:  x+ = x + T e,  u = 0.1 x + (0.2 + 0.1 T/2) e
// (x holds the trapezoidal integral up to the previous sample).
StateSpace pi_tustin() {
  StateSpace k;
  k.a = Eigen::MatrixXd::Constant(1, 1, 1.0);
  k.b = Eigen::MatrixXd::Constant(1, 1, kTs);
  k.c = Eigen::MatrixXd::Constant(1, 1, 0.1);
  k.d = Eigen::MatrixXd::Constant(1, 1, 0.2 + 0.1 * kTs / 2);
  k.ts = kTs;
  return k;
}

// A stable second-order controller without integral action.
StateSpace lowpass() {
  StateSpace k;
  k.a.resize(2, 2);
  k.a << 0.5, 0.1, -0.2, 0.7;
  k.b = Eigen::Vector2d(1.0, 0.5);
  k.c.resize(1, 2);
  k.c << 0.3, -0.1;
  k.d = Eigen::MatrixXd::Constant(1, 1, 0.05);
  k.ts = kTs;
  return k;
}

TEST(ControllerExecutor, LinearRecursionInsideLimits) {
  const StateSpace k = lowpass();
  ControllerExecutor ex(k, Limits{-1e9, 1e9}, 1.0);
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  for (int i = 0; i < 50; ++i) {
    const double e = std::sin(0.3 * i);
    const double expected = 1.0 + (k.c * x)(0) + k.d(0, 0) * e;
    EXPECT_NEAR(ex.step(e), expected, 1e-14);
    x = k.a * x + k.b * e;
    EXPECT_FALSE(ex.saturated());
  }
  EXPECT_FALSE(ex.integral_action());
  EXPECT_FALSE(ex.anti_windup_active());
}

// Third order with integral action: the low-pass in series with a discrete integrator.
StateSpace lowpass_with_integrator() {
  const StateSpace lp = lowpass();
  StateSpace k;
  k.a = Eigen::MatrixXd::Zero(3, 3);
  k.a.topLeftCorner(2, 2) = lp.a;
  k.a(2, 2) = 1.0;  // x3+ = x3 + T e
  k.b = Eigen::Vector3d(lp.b(0), lp.b(1), kTs);
  k.c.resize(1, 3);
  k.c << lp.c(0, 0), lp.c(0, 1), 2.0;
  k.d = lp.d;
  k.ts = kTs;
  return k;
}

TEST(ControllerExecutor, ObserverAntiWindupIsTheLinearControllerInsideTheLimits) {
  const StateSpace k = lowpass_with_integrator();
  ControllerExecutor ex(k, Limits{-1e9, 1e9}, 0.5, AntiWindup::observer);
  EXPECT_TRUE(ex.integral_action());
  EXPECT_TRUE(ex.observer_anti_windup());
  // Opt-in only: automatic gives the conditional update.
  EXPECT_FALSE(ControllerExecutor(k, Limits{}, 0.5).observer_anti_windup());
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int i = 0; i < 200; ++i) {
    const double e = std::sin(0.05 * i);
    EXPECT_NEAR(ex.step(e), 0.5 + (k.c * x)(0) + k.d(0, 0) * e, 1e-12) << i;
    x = k.a * x + k.b * e;
  }
}

TEST(ControllerExecutor, ObserverAntiWindupBoundsTheStateWhileSaturated) {
  // A constant error the command can never answer (limits 0..5 V): without anti-windup the
  // integrator grows without bound; in the observer form the state settles where the applied
  // command (the limit) is what the controller asks for.
  const StateSpace k = lowpass_with_integrator();
  ControllerExecutor observer(k, Limits{0.0, 5.0}, 2.5, AntiWindup::observer);
  ControllerExecutor none(k, Limits{0.0, 5.0}, 2.5, AntiWindup::none);
  ASSERT_TRUE(observer.observer_anti_windup());
  for (int i = 0; i < 20000; ++i) {
    observer.step(10.0);
    none.step(10.0);
  }
  EXPECT_DOUBLE_EQ(observer.last_command(), 5.0);
  EXPECT_TRUE(observer.saturated());
  EXPECT_LT(observer.state().norm(), 100.0);
  EXPECT_GT(none.state().norm(), 900.0);  // the integral of 10 over 100 s
  // Released at once when the error reverses: the command leaves the upper limit on the next
  // ticks instead of first unwinding 100 s of integral.
  int ticks_at_limit = 0;
  while (observer.step(-10.0) >= 5.0 && ticks_at_limit < 1000) ++ticks_at_limit;
  EXPECT_LT(ticks_at_limit, 5);
}

TEST(ControllerExecutor, ConditionalUpdateResumesOnceTheErrorReverses) {
  // Saturated high with the integral held; then the error reverses while the unsaturated command
  // is still above the limit. The integral must unwind from that tick on, not stay held.
  const StateSpace k = lowpass_with_integrator();
  ControllerExecutor ex(k, Limits{0.0, 5.0}, 2.5);
  ASSERT_TRUE(ex.anti_windup_active());
  for (int i = 0; i < 2000; ++i) ex.step(10.0);
  ASSERT_TRUE(ex.saturated());
  // The integrator is state 3 (x3+ = x3 + T e): held while the error drives into the limit, the
  // low-pass states run on; moving down once the error reverses.
  const Eigen::VectorXd held = ex.state();
  ex.step(10.0);
  EXPECT_DOUBLE_EQ(ex.state()(2), held(2));
  ex.step(-1.0);
  EXPECT_LT(ex.state()(2), held(2));
}

TEST(ControllerExecutor, PiIntegratesConstantError) {
  ControllerExecutor ex(pi_tustin(), Limits{}, 2.5);
  EXPECT_TRUE(ex.integral_action());
  EXPECT_TRUE(ex.anti_windup_active());
  // e = 1 deg for 1 s: u = 2.5 + 0.2 + 0.1 * t (trapezoid of a constant is exact).
  double u = 0;
  for (int i = 0; i < 200; ++i) u = ex.step(1.0);
  EXPECT_NEAR(u, 2.5 + 0.2 + 0.1 * (199 * kTs + kTs / 2), 1e-12);
}

TEST(ControllerExecutor, SaturatesAndClampsIntegrator) {
  const Limits limits{0.0, 5.0};
  ControllerExecutor with_aw(pi_tustin(), limits, 2.5);
  ControllerExecutor without_aw(pi_tustin(), limits, 2.5, AntiWindup::none);
  // Large positive error for 10 s: both saturate at 5 V.
  for (int i = 0; i < 2000; ++i) {
    EXPECT_LE(with_aw.step(20.0), 5.0);
    without_aw.step(20.0);
  }
  EXPECT_TRUE(with_aw.saturated());
  EXPECT_DOUBLE_EQ(with_aw.last_command(), 5.0);
  // The clamped integrator stopped where the output reached the limit; the free one wound up.
  EXPECT_LE(0.1 * with_aw.state()(0) + 2.5, 5.0 + 0.1 * kTs * 20.0 + 1e-12);
  EXPECT_GT(without_aw.state()(0), 10.0 * with_aw.state()(0));
  // Reverse the error: with anti-windup the command leaves the upper limit at once.
  const double back = with_aw.step(-5.0);
  EXPECT_LT(back, 5.0);
  EXPECT_DOUBLE_EQ(without_aw.step(-5.0), 5.0);
}

TEST(ControllerExecutor, LowerLimitAndUnwindingAllowed) {
  ControllerExecutor ex(pi_tustin(), Limits{0.0, 5.0}, 2.5);
  for (int i = 0; i < 1000; ++i) ex.step(-30.0);
  EXPECT_DOUBLE_EQ(ex.last_command(), 0.0);
  const double x_held = ex.state()(0);
  // A positive error while below the lower limit moves the state back (update allowed).
  ex.step(1.0);
  EXPECT_GT(ex.state()(0), x_held);
}

TEST(ControllerExecutor, BumplessWithIntegralAction) {
  ControllerExecutor ex(pi_tustin(), Limits{}, 2.5);
  EXPECT_TRUE(ex.initialize_bumpless(3.7));
  for (int i = 0; i < 100; ++i) EXPECT_NEAR(ex.step(0.0), 3.7, 1e-13);
  ex.reset();
  EXPECT_NEAR(ex.step(0.0), 2.5, 1e-15);
}

TEST(ControllerExecutor, BumplessWithoutIntegralActionIsOnlyInstantaneous) {
  ControllerExecutor ex(lowpass(), Limits{}, 2.5);
  EXPECT_FALSE(ex.initialize_bumpless(3.0));
  EXPECT_NEAR(ex.last_command(), 3.0, 1e-14);
  EXPECT_NEAR(ex.step(0.0), 3.0, 1e-14);  // output continuous at the switch
}

TEST(ControllerExecutor, StepDoesNotAllocate) {
  ControllerExecutor ex(lowpass(), Limits{}, 2.5);
  ControllerExecutor pi(pi_tustin(), Limits{}, 2.5);
  const long before = vvt::test::allocation_count();
  double sink = 0;
  for (int i = 0; i < 10000; ++i)
    sink += ex.step(0.01 * (i % 7)) + pi.step(100.0 * ((i / 500) % 2 ? 1 : -1));
  const long after = vvt::test::allocation_count();
  EXPECT_EQ(after, before);
  EXPECT_TRUE(std::isfinite(sink));
}

// A dead sensor (NaN error) must not read as zero error: the output says so and the state is kept.
TEST(ControllerExecutor, NonFiniteErrorGivesANonFiniteOutputAndKeepsTheState) {
  ControllerExecutor ex(pi_tustin(), Limits{}, 2.5);
  ex.step(1.0);
  ex.step(1.0);
  const Eigen::VectorXd before = ex.state();
  EXPECT_TRUE(std::isnan(ex.step(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(ex.last_unsaturated()));
  EXPECT_EQ(ex.state(), before);
  EXPECT_TRUE(std::isnan(ex.step(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isfinite(ex.step(0.5)));  // recovers with a good measurement
}

TEST(ControllerExecutor, RejectsUnusableControllers) {
  StateSpace continuous = pi_tustin();
  continuous.ts = 0.0;
  EXPECT_THROW(ControllerExecutor(continuous, Limits{}, 0.0), vvt::InvalidArgument);
  StateSpace mimo = lowpass();
  mimo.b = Eigen::MatrixXd::Ones(2, 2);
  mimo.d = Eigen::MatrixXd::Zero(1, 2);
  EXPECT_THROW(ControllerExecutor(mimo, Limits{}, 0.0), vvt::InvalidArgument);
  EXPECT_THROW(ControllerExecutor(pi_tustin(), Limits{5.0, 0.0}, 0.0), vvt::InvalidArgument);
  EXPECT_THROW(ControllerExecutor(pi_tustin(), Limits{}, std::numeric_limits<double>::infinity()),
               vvt::InvalidArgument);
}

}  // namespace
