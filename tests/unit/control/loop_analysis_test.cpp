// Loop analysis: margins against closed forms, closed-loop poles, and the sampled bench loop
// (hold, quantisation, limits, anti-windup).

#include "vvt/control/loop_analysis.hpp"

#include <cmath>
#include <iostream>

#include <gtest/gtest.h>

#include "vvt/control/occ_design.hpp"
#include "vvt/control/pi_controller.hpp"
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

// The zero controller of an inactive OCC constraint, and a gain so small it is rounding noise:
// L = k / (s + 1)^3 still crosses -180 deg at sqrt(3), but a "gain margin" of 8 / k (1.6e201 here,
// 4322 dB in the report that found it) means nothing. The margins are absent, with the reason.
TEST(LoopAnalysis, ANumericallyZeroLoopGainHasNoMarginsAndSaysWhy) {
  for (const double k : {0.0, 5e-201}) {
    const LoopAnalysis a = analyze_loop(tf({1.0}, {1, 3, 3, 1}),
                                        vvt::lti::static_gain(Eigen::MatrixXd::Constant(1, 1, k)));
    EXPECT_TRUE(a.stable);  // the open-loop plant is stable
    EXPECT_FALSE(std::isfinite(a.gain_margin)) << k;
    EXPECT_FALSE(std::isfinite(a.gain_margin_db));
    EXPECT_TRUE(std::isnan(a.phase_crossover_rad_s));
    EXPECT_FALSE(std::isfinite(a.phase_margin_deg));
    EXPECT_NE(a.margins_absent_reason.find("numerically zero"), std::string::npos)
        << a.margins_absent_reason;
  }
  // Just above the threshold the margins are there again (GM = 8 / k: 8e9, 199 dB).
  const LoopAnalysis small = analyze_loop(
      tf({1.0}, {1, 3, 3, 1}), vvt::lti::static_gain(Eigen::MatrixXd::Constant(1, 1, 1e-9)));
  EXPECT_TRUE(small.margins_absent_reason.empty());
  EXPECT_NEAR(small.gain_margin, 8e9, 1.0);
}

TEST(LoopAnalysis, RejectsMixedDomains) {
  const auto g = tf({1.0}, {1, 1});
  const auto gd = vvt::lti::c2d(g, 0.01);
  EXPECT_THROW(analyze_loop(g, gd), vvt::InvalidArgument);
}

// x+ = a x + b u, y = x, u = -K h with h the measurement held for N ticks: over one period
// x_N = (a^N - K b (1 - a^N) / (1 - a)) x_0, the one nonzero eigenvalue of the monodromy matrix.
TEST(MultirateLoop, FirstOrderPlantUnderHeldStaticGainHasTheClosedForm) {
  const double a = 0.9, b = 0.5, gain = 3.0, ts = 0.005;
  const vvt::lti::StateSpace g{Eigen::MatrixXd::Constant(1, 1, a),
                               Eigen::MatrixXd::Constant(1, 1, b), Eigen::MatrixXd::Ones(1, 1),
                               Eigen::MatrixXd::Zero(1, 1), ts};
  const vvt::lti::StateSpace k = vvt::lti::static_gain(Eigen::MatrixXd::Constant(1, 1, gain), ts);
  for (int n = 1; n <= 6; ++n) {
    const double an = std::pow(a, n);
    const double expected = std::abs(an - gain * b * (1.0 - an) / (1.0 - a));
    const MultirateStability m = analyze_multirate_loop(g, k, n);
    EXPECT_NEAR(m.spectral_radius, expected, 1e-12) << n;
    EXPECT_EQ(m.stable, expected < 1.0) << n;
    EXPECT_NEAR(m.period_s, n * ts, 1e-15);
  }
  // |0.9 - 1.5| = 0.6 at every tick; at N = 4 the same gain is unstable (-4.50).
  EXPECT_TRUE(analyze_multirate_loop(g, k, 1).stable);
  EXPECT_FALSE(analyze_multirate_loop(g, k, 4).stable);
}

TEST(MultirateLoop, RatioOneGivesTheClosedLoopPoles) {
  // Strictly proper (the bench loop applies a feedthrough to the previous command, the linear
  // loop algebraically, so only then are the two the same loop).
  const auto g = vvt::lti::c2d(tf({647.2}, {1, 7.615, 20.67}), 0.005);
  const Controller pi = pi_controller(0.2, 0.1, 0.005, Limits{});
  const LoopAnalysis linear = analyze_loop(g, pi.discrete);
  const MultirateStability m = analyze_multirate_loop(g, pi.discrete, 1);
  double largest = 0.0;
  for (const auto& p : linear.closed_loop_poles) largest = std::max(largest, std::abs(p));
  EXPECT_NEAR(m.spectral_radius, largest, 1e-10);
  // Every closed-loop pole is an eigenvalue of the one-tick transition.
  for (const auto& p : linear.closed_loop_poles) {
    double nearest = 1e300;
    for (const auto& e : m.eigenvalues) nearest = std::min(nearest, std::abs(e - p));
    EXPECT_LT(nearest, 1e-9) << p;
  }
}

TEST(MultirateLoop, AgreesWithTheSampledSimulation) {
  // The held static gain of the closed-form test in the bench simulation (no limits, no
  // quantisation): the step response settles at ratio 1 and grows without bound at ratio 4.
  const vvt::lti::StateSpace g{Eigen::MatrixXd::Constant(1, 1, 0.9),
                               Eigen::MatrixXd::Constant(1, 1, 0.5), Eigen::MatrixXd::Ones(1, 1),
                               Eigen::MatrixXd::Zero(1, 1), 0.005};
  const vvt::lti::StateSpace k = vvt::lti::static_gain(Eigen::MatrixXd::Constant(1, 1, 3.0), 0.005);
  SampledLoopOptions o;
  o.quant_deg = 0.0;
  o.duration_s = 0.5;
  o.step_deg = 1.0;
  o.anti_windup = AntiWindup::none;
  for (const int ratio : {1, 4}) {
    o.ratio = ratio;
    const StepSimulation s = simulate_sampled_step(g, k, Limits{-1e12, 1e12}, o);
    const double tail = s.y.tail(20).cwiseAbs().maxCoeff();
    if (analyze_multirate_loop(g, k, ratio).stable) {
      EXPECT_LT(tail, 10.0) << ratio;
    } else {
      EXPECT_GT(tail, 1e6) << ratio;
    }
  }
  EXPECT_THROW(analyze_multirate_loop(g, k, 0), vvt::InvalidArgument);
}

TEST(SampledLoop, AntiWindupDoesNotLockTheEq30Design) {
  // The main job's Eq. 30 design (integrator in series, Ybar = 10) on the nominal Eq. 25 plant, in
  // the 20 ms bench loop (0-5 V around 2.5 V, 1 deg resolution), 20 deg step: the command
  // saturates at once. Holding the 4-state controller while the output has already overshot left
  // it locked at the limit (50 deg overshoot, never settled); both anti-windup schemes must bring
  // it back.
  const auto g = tf({0.0003, -0.06, 647.2}, {1, 7.615, 20.67});
  OccDesignSpec spec;
  spec.variant = OccVariant::integrator;
  spec.ybar = 10.0;
  spec.r = Eigen::VectorXd::Ones(1);
  const Controller c = design_occ_controller(g, spec);
  ASSERT_TRUE(analyze_multirate_loop(vvt::lti::c2d(g, 0.005), c.discrete, 4).stable);
  SampledLoopOptions o;  // 20 deg step, ratio 4, 1 deg, u0 2.5 V, 3 s
  StepMetricsOptions m;
  m.y_final = o.step_deg;
  m.band_deg = 1.0;
  m.effort_window_s = o.duration_s;
  m.u_reference = o.u0;
  for (const AntiWindup scheme : {AntiWindup::automatic, AntiWindup::observer}) {
    o.anti_windup = scheme;
    const StepSimulation s = simulate_sampled_step(g, c.discrete, Limits{}, o);
    const StepMetrics r = step_metrics(s.t, s.y, s.u, m);
    std::cout << "Eq. 30 on the 20 ms bench loop, "
              << (scheme == AntiWindup::observer ? "observer" : "conditional") << ": OS "
              << r.overshoot_deg << " deg, settling " << r.settling_time_s << " s\n";
    EXPECT_TRUE(r.settled);
    EXPECT_LT(r.overshoot_deg, 10.0);
  }
}

TEST(SampledLoop, WithoutLimitsOrQuantisationItApproachesTheLinearLoop) {
  const auto g = tf({0.0003, -0.06, 647.2}, {1, 7.615, 20.67});
  const Controller pi = pi_controller(0.2, 0.1, 0.005, Limits{-1e6, 1e6});
  SampledLoopOptions o;
  o.ratio = 1;
  o.quant_deg = 0.0;
  o.duration_s = 3.0;
  const StepSimulation s = simulate_sampled_step(g, pi.discrete, pi.limits, o);
  const StepSimulation lin = simulate_linear_step(g, pi.continuous.value(), 20.0, 3.0, 0.005);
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
