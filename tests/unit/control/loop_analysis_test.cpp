// Loop analysis: margins against closed forms, closed-loop poles, and the sampled bench loop
// (hold, quantisation, limits, anti-windup).

#include "vvt/control/loop_analysis.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "vvt/control/occ_design.hpp"
#include "vvt/control/step_metrics.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace {

using namespace vvt::control;

vvt::lti::StateSpace tf(std::initializer_list<double> num, std::initializer_list<double> den) {
  Eigen::VectorXd n(static_cast<Eigen::Index>(num.size())),
      d(static_cast<Eigen::Index>(den.size()));
  Eigen::Index i = 0;
  for (double x : num) n(i++) = x;
  i = 0;
  for (double x : den) d(i++) = x;
  return vvt::lti::to_state_space(vvt::lti::TransferFunction{n, d, 0.0});
}

TEST(LoopAnalysis, MarginsOfAThirdOrderLoop) {
  // L = k / (s + 1)^3: phase -180 deg at w = sqrt(3), |L| = k / 8 there -> GM = 8 / k.
  const double k = 2.0;
  const LoopAnalysis a = analyze_loop(tf({1.0}, {1, 3, 3, 1}),
                                      vvt::lti::static_gain(Eigen::MatrixXd::Constant(1, 1, k)));
  EXPECT_TRUE(a.stable);
  EXPECT_NEAR(a.gain_margin, 8.0 / k, 1e-8);
  EXPECT_NEAR(a.phase_crossover_rad_s, std::sqrt(3.0), 1e-8);
  // |L(jw)| = 1 at w = sqrt(k^(2/3) - 1); PM = 180 - 3 atan(w).
  const double wc = std::sqrt(std::pow(k, 2.0 / 3.0) - 1.0);
  EXPECT_NEAR(a.gain_crossover_rad_s, wc, 1e-8);
  EXPECT_NEAR(a.phase_margin_deg, 180.0 - 3.0 * std::atan(wc) * 180.0 / M_PI, 1e-6);
  // Closed-loop poles: (s + 1)^3 + k = 0.
  for (const auto& p : a.closed_loop_poles)
    EXPECT_NEAR(std::abs(std::pow(p + 1.0, 3) + k), 0.0, 1e-9);
  // Above the gain margin the loop is unstable.
  EXPECT_FALSE(analyze_loop(tf({1.0}, {1, 3, 3, 1}),
                            vvt::lti::static_gain(Eigen::MatrixXd::Constant(1, 1, 9.0)))
                   .stable);
}

TEST(LoopAnalysis, RejectsMixedDomains) {
  const auto g = tf({1.0}, {1, 1});
  const auto gd = vvt::lti::c2d(g, 0.01);
  EXPECT_THROW(analyze_loop(g, gd), vvt::InvalidArgument);
}

TEST(SampledLoop, WithoutLimitsOrQuantisationItApproachesTheLinearLoop) {
  const auto g = tf({0.0003, -0.06, 647.2}, {1, 7.615, 20.67});
  const Controller pi = pi_controller(0.2, 0.1, 0.005, Limits{-1e6, 1e6});
  SampledLoopOptions o;
  o.ratio = 1;
  o.quant_deg = 0.0;
  o.duration_s = 3.0;
  const StepSimulation s = simulate_sampled_step(g, pi.discrete, pi.limits, o);
  const StepSimulation lin = simulate_linear_step(g, pi.continuous, 20.0, 3.0, 0.005);
  ASSERT_EQ(s.y.size(), lin.y.size());
  // A 5 ms loop around a ~25 rad/s crossover: close to the continuous loop but not equal.
  EXPECT_LT((s.y - lin.y).cwiseAbs().maxCoeff(), 2.0);
  EXPECT_NEAR(s.y(s.y.size() - 1), 20.0, 1.0);
}

TEST(SampledLoop, HoldQuantisationAndLimits) {
  const auto g = tf({0.0003, -0.06, 647.2}, {1, 7.615, 20.67});
  const Controller pi = pi_controller(0.2, 0.1);
  SampledLoopOptions o;  // ratio 4, 1 deg, 0..5 V around 2.5 V
  o.duration_s = 4.0;
  const StepSimulation s = simulate_sampled_step(g, pi.discrete, pi.limits, o);
  for (Eigen::Index i = 0; i < s.u.size(); ++i) {
    EXPECT_GE(s.u(i), 0.0);
    EXPECT_LE(s.u(i), 5.0);
    EXPECT_EQ(s.y_measured(i), std::round(s.y_measured(i)));  // 1 deg resolution
    if (i % 4 != 0) {
      EXPECT_EQ(s.y_measured(i), s.y_measured(i - i % 4));  // held between measurements
    }
  }
  // kp e = 0.2 * 20 = 4 V above u0 = 2.5 V: saturated at the step.
  EXPECT_DOUBLE_EQ(s.u(0), 5.0);
  StepMetricsOptions mo;
  mo.y_final = 20.0;
  mo.band_deg = 1.0;
  const StepMetrics m = step_metrics(s.t, s.y, s.u, mo);
  EXPECT_TRUE(m.settled);
  EXPECT_LT(m.settling_time_s, 3.0);
}

TEST(SampledLoop, AntiWindupShortensRecoveryFromSaturation) {
  // A slow plant and a strong integrator: the step drives the command into the 5 V limit for a
  // while; without anti-windup the integrator winds up and the overshoot grows.
  const auto g = tf({2.0}, {5, 1});
  const Controller pi = pi_controller(0.05, 2.0, 0.005, Limits{0.0, 5.0});
  SampledLoopOptions o;
  o.ratio = 1;
  o.quant_deg = 0.0;
  o.duration_s = 30.0;
  o.u0 = 2.5;
  o.step_deg = 4.0;  // needs 2 V of the 2.5 V headroom in steady state, far more transiently
  o.anti_windup = AntiWindup::automatic;
  const StepSimulation with = simulate_sampled_step(g, pi.discrete, pi.limits, o);
  o.anti_windup = AntiWindup::none;
  const StepSimulation without = simulate_sampled_step(g, pi.discrete, pi.limits, o);
  StepMetricsOptions mo;
  mo.y_final = 4.0;
  const double os_with = step_metrics(with.t, with.y, with.u, mo).overshoot_deg;
  const double os_without = step_metrics(without.t, without.y, without.u, mo).overshoot_deg;
  EXPECT_LT(os_with, 0.5 * os_without);
}

TEST(SampledLoop, RejectsBadOptions) {
  const auto g = tf({1.0}, {1, 1});
  const Controller pi = pi_controller(0.2, 0.1);
  SampledLoopOptions o;
  o.ratio = 0;
  EXPECT_THROW(simulate_sampled_step(g, pi.discrete, pi.limits, o), vvt::InvalidArgument);
  o.ratio = 1;
  EXPECT_THROW(simulate_sampled_step(vvt::lti::c2d(g, 0.01), pi.discrete, pi.limits, o),
               vvt::InvalidArgument);
}

}  // namespace
