// Closed-loop acceptance of the simulated bench against the paper: the engine-cycle oscillation
// under P control (Figs. 11-12), the identified models (§5.1, Appendix) and the PI step table
// (Table 3).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <vector>

#include "sim_test_support.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/control/pi_controller.hpp"
#include "vvt/ident/identify.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/sim/control_loop.hpp"
#include "vvt/sim/experiment_runner.hpp"

namespace vvt::sim {
namespace {

ExperimentResult run_at(const ExperimentPlan& plan, double rpm, double psi,
                        std::uint64_t seed = 1) {
  SimulationSetup setup;
  setup.operating_point = {.rpm = rpm, .oil_psi = psi, .oil_temp_c = 90.0};
  setup.seed = seed;
  return run_experiment(plan, setup);
}

TEST(ClosedLoopAcceptance, PControlOscillatesAtTheEngineCycleFrequency) {
  for (double rpm : {1000.0, 1500.0}) {
    ExperimentPlan plan;
    // P control 0.1 V/deg holding 14 deg: a constant reference is a step plan with one level.
    StepTestPlan hold;
    hold.controller.discrete = lti::static_gain(Eigen::MatrixXd::Constant(1, 1, 0.1), 0.005);
    hold.controller.kind = control::ControllerKind::manual;
    hold.steps_deg = {14.0};
    hold.hold_s = 20.0;
    hold.settle_s = 2.0;
    plan.kind = hold;
    const auto result = run_at(plan, rpm, 60.0);
    std::vector<double> y(result.record.y.data(), result.record.y.data() + result.record.y.size());
    const double sample_period = 120.0 / rpm / 4.0;
    const double peak = testing::spectral_peak_hz(y, sample_period);
    std::printf("P 0.1 V/deg at 14 deg, %4.0f rpm: spectral peak %.3f Hz (rpm/120 = %.3f Hz)\n",
                rpm, peak, rpm / 120.0);
    EXPECT_NEAR(peak, rpm / 120.0, 0.05 * rpm / 120.0);
  }
}

struct PlantSummary {
  double dc_gain = 0.0;
  std::vector<std::complex<double>> poles;
};

PlantSummary summarize(const lti::StateSpace& continuous) {
  PlantSummary s;
  s.dc_gain = lti::dc_gain(continuous)(0, 0);
  const Eigen::VectorXcd p = lti::poles(continuous);
  for (Eigen::Index i = 0; i < p.size(); ++i) s.poles.push_back(p(i));
  return s;
}

void print_plant(const char* label, const PlantSummary& s) {
  std::printf("%s: DC gain %.2f deg/V, poles", label, s.dc_gain);
  for (const auto& p : s.poles) std::printf(" (%.3f%+.3fj)", p.real(), p.imag());
  std::printf("\n");
}

TEST(ClosedLoopAcceptance, IdentifiedModelsLookLikeThePapers) {
  // Paper Table 2: PRBS order 13, 12 deg around 14 deg, kp 0.1 V/deg, 60 psi; q = 60 / 90.
  for (double rpm : {1000.0, 1500.0}) {
    ExperimentPlan plan;
    plan.kind = PrbsIdPlan{};  // defaults are the paper's settings, settle 2 s
    const auto result = run_at(plan, rpm, 60.0);
    ident::IdentifyOptions options;
    options.kp = 0.1;
    options.reference_nominal = 14.0;
    options.markov_count = rpm == 1000.0 ? 90 : 60;

    options.order = 2;
    const auto second = ident::identify(result.record, options);
    const auto s2 = summarize(second.open_loop_continuous);
    std::printf("%4.0f rpm ", rpm);
    print_plant("2nd order", s2);
    EXPECT_TRUE(lti::is_stable(second.open_loop_continuous));
    EXPECT_GE(s2.dc_gain, 20.0);
    EXPECT_LE(s2.dc_gain, 60.0);
    for (const auto& p : s2.poles) {
      EXPECT_GE(std::abs(p), 1.0);
      EXPECT_LE(std::abs(p), 30.0);
    }
  }
}

// Automatic order (issue 14): on the default `vvtctl simulate --plan prbs_id` experiments (seed 1)
// the order chosen from the data is the phaser's 2, at both speeds. The largest-gap rule chose 1
// at 1500 rpm / 60 psi (eigenvalues 420.7, 6.71, 0.51, ...; gaps 63x and 13x).
TEST(ClosedLoopAcceptance, AutomaticOrderIsThePhasersSecond) {
  for (double rpm : {1000.0, 1500.0}) {
    ExperimentPlan plan;
    plan.kind = PrbsIdPlan{};
    const auto result = run_at(plan, rpm, 60.0);
    ident::IdentifyOptions options;
    options.kp = 0.1;
    options.refine = ident::IdentifyRefinement::none;  // the order is the cover's choice
    const auto r = ident::identify(result.record, options);
    std::printf("%4.0f rpm automatic order %d (gap %.1f), eigenvalues %.4g %.4g %.4g\n", rpm,
                r.order, r.fit.eigenvalue_gap_ratio, r.eigenvalues(0), r.eigenvalues(1),
                r.eigenvalues(2));
    EXPECT_EQ(r.order, 2) << rpm;
  }
}

// Too high an order on the simulated phaser (issue 14): with Markov covariances a 4th order at
// 1500 rpm puts a lightly damped pair near 87.5 Hz, above the 25 Hz measurement Nyquist frequency
// and aliased onto the engine cycle's 12.5 Hz (the refinement, not run here to keep the test
// short, drives its damping to ~2e-7). Reported as an unresolved mode; the automatic order's
// model has none.
TEST(ClosedLoopAcceptance, AnOrderTooHighIsReportedAsAnUnresolvedMode) {
  ExperimentPlan plan;
  plan.kind = PrbsIdPlan{};
  const auto result = run_at(plan, 1500.0, 40.0, 3);
  ident::IdentifyOptions options;
  options.kp = 0.1;
  const auto automatic = ident::identify(result.record, options);
  EXPECT_TRUE(automatic.diagnostics.unresolved_modes.empty());
  for (const auto& w : automatic.warnings) {
    EXPECT_NE(w.code, ident::IdentifyWarningCode::unresolved_mode) << w.message;
  }
  options.order = 4;
  options.refine = ident::IdentifyRefinement::none;
  const auto too_high = ident::identify(result.record, options);
  const auto& dg = too_high.diagnostics;
  EXPECT_NEAR(dg.measurement_nyquist_hz, 25.0, 0.01);
  ASSERT_FALSE(dg.unresolved_modes.empty());
  bool warned = false;
  for (const auto& w : too_high.warnings)
    warned |= w.code == ident::IdentifyWarningCode::unresolved_mode;
  EXPECT_TRUE(warned);
  const auto& m = dg.unresolved_modes.front();
  EXPECT_EQ(m.kind, ident::UnresolvedMode::Kind::aliased);
  EXPECT_GT(m.frequency_hz, dg.measurement_nyquist_hz);
  EXPECT_LT(m.damping, ident::kAliasedModeDamping);
  EXPECT_NEAR(m.alias_hz, 1500.0 / 120.0, 0.5);  // the engine-cycle frequency
  std::printf("order 4 at 1500 rpm: unresolved mode %.2f Hz, damping %.3g, alias %.2f Hz\n",
              m.frequency_hz, m.damping, m.alias_hz);
}

// The paper's 4th-order models carry the engine-cycle mode at rpm/120 Hz (Fig. 13). With output
// covariances from the data (covariance=data: the residual's cam-torque resonance enters the
// q-Markov data matrix) the identified 4th-order model must carry it too, within 10 %.
TEST(ClosedLoopAcceptance, FourthOrderModelsShowTheEngineCycleMode) {
  for (double rpm : {1000.0, 1500.0}) {
    ExperimentPlan plan;
    plan.kind = PrbsIdPlan{};
    const auto result = run_at(plan, rpm, 60.0);
    ident::IdentifyOptions options;
    options.kp = 0.1;
    options.reference_nominal = 14.0;
    options.markov_count = rpm == 1000.0 ? 90 : 60;
    options.order = 4;
    // The paper's covariances come from the data: the residual's engine-cycle resonance enters.
    options.covariance = ident::IdentifyCovariance::data;
    const auto fourth = ident::identify(result.record, options);
    ASSERT_TRUE(fourth.residual_resonance.found);
    std::printf("%4.0f rpm residual resonance %.3f Hz, zeta %.3f, variance %.3f deg^2\n", rpm,
                fourth.residual_resonance.frequency_hz, fourth.residual_resonance.damping,
                fourth.residual_resonance.variance);
    const auto s4 = summarize(fourth.open_loop_continuous);
    std::printf("%4.0f rpm ", rpm);
    print_plant("4th order", s4);
    const double target_hz = rpm / 120.0;
    double nearest_hz = 0.0;
    for (const auto& p : s4.poles) {
      const double hz = std::abs(p.imag()) / (2.0 * std::numbers::pi);
      if (std::abs(hz - target_hz) < std::abs(nearest_hz - target_hz)) nearest_hz = hz;
    }
    std::printf("%4.0f rpm 4th-order mode nearest rpm/120: %.3f Hz (target %.3f)\n", rpm,
                nearest_hz, target_hz);
    EXPECT_NEAR(nearest_hz, target_hz, 0.1 * target_hz);
  }
}

struct StepRow {
  testing::StepMetrics up, down;
};

StepRow step_test(const control::Controller& controller, double rpm, double psi) {
  ExperimentPlan plan;
  StepTestPlan steps;
  steps.controller = controller;
  steps.steps_deg = {0.0, 20.0, 0.0};
  steps.hold_s = 5.0;
  steps.settle_s = 1.0;
  plan.kind = steps;
  const auto result = run_at(plan, rpm, psi);
  EXPECT_EQ(result.fallback, FallbackReason::none);
  const auto avg = testing::cycle_average(result.record);
  return {testing::step_metrics(avg, 5.0, 10.0, 0.0, 20.0, 1.0),
          testing::step_metrics(avg, 10.0, 15.0, 20.0, 0.0, 1.0)};
}

TEST(ClosedLoopAcceptance, BaselinePiStepsLikeTable3) {
  const auto pi = control::pi_controller(0.2, 0.1, 0.005);
  std::printf(
      "PI Eq. 26, steps 0->20->0 deg (metrics on the engine-cycle mean of the measured "
      "phase; band 1 deg)\n");
  std::printf(" rpm psi | 0->20: overshoot settling rise | 20->0: overshoot settling rise\n");
  const double points[8][2] = {{900, 45}, {1200, 45}, {1500, 45}, {1800, 45},
                               {900, 60}, {1200, 60}, {1500, 60}, {1800, 60}};
  for (const auto& point : points) {
    const auto row = step_test(pi, point[0], point[1]);
    std::printf("%4.0f %3.0f |   %5.2f  %6.2f  %5.2f      |   %5.2f  %6.2f  %5.2f\n", point[0],
                point[1], row.up.overshoot_deg, row.up.settling_s, row.up.rise_s,
                row.down.overshoot_deg, row.down.settling_s, row.down.rise_s);
    // 0 -> 20: the paper's bounds. 20 -> 0 ends on the retard stop, which takes the overshoot and
    // the slow integral approach away; there the rise time is the check.
    EXPECT_GE(row.up.overshoot_deg, 2.0);
    EXPECT_LE(row.up.overshoot_deg, 9.0);
    EXPECT_GE(row.up.settling_s, 1.2);
    EXPECT_LE(row.up.settling_s, 3.0);
    EXPECT_GE(row.up.rise_s, 0.1);
    EXPECT_LE(row.up.rise_s, 0.5);
    EXPECT_GE(row.down.rise_s, 0.1);
    EXPECT_LE(row.down.rise_s, 0.5);
  }
}

TEST(ClosedLoopAcceptance, DualInputOccHasLowerOvershootThanPiLikeTable3) {
  // Nominal model: 2nd-order plant identified at 1500 rpm / 60 psi with the paper's settings.
  ExperimentPlan id_plan;
  id_plan.kind = PrbsIdPlan{};
  const auto id_run = run_at(id_plan, 1500.0, 60.0);
  ident::IdentifyOptions options;
  options.kp = 0.1;
  options.reference_nominal = 14.0;
  options.markov_count = 60;
  options.order = 2;
  const auto model = ident::identify(id_run.record, options);
  print_plant("nominal 1500 rpm / 60 psi", summarize(model.open_loop_continuous));

  control::OccDesignSpec spec;
  spec.variant = control::OccVariant::dual_input;
  spec.ybar = 200.0;
  spec.r = Eigen::Vector2d(1.0, 20.0);
  const auto occ = control::design_occ_controller(model.open_loop_continuous, spec);
  const auto pi = control::pi_controller(0.2, 0.1, 0.005);

  std::printf("Table 3 (simulated bench; engine-cycle mean of the measured phase, band 1 deg)\n");
  std::printf(
      "            |        0 -> 20 deg (advance)          |         20 -> 0 deg (retard)\n");
  std::printf(
      " rpm  psi   | overshoot  settling(s)  rise(s)        | overshoot  settling(s)  "
      "rise(s)\n");
  std::printf(
      "            |  PI  OCC    PI   OCC    PI   OCC       |  PI  OCC    PI   OCC    PI   "
      "OCC\n");
  const double points[8][2] = {{900, 45}, {1200, 45}, {1500, 45}, {1800, 45},
                               {900, 60}, {1200, 60}, {1500, 60}, {1800, 60}};
  int occ_lower = 0;
  for (const auto& point : points) {
    const auto p = step_test(pi, point[0], point[1]);
    const auto o = step_test(occ, point[0], point[1]);
    std::printf(
        "%4.0f  %3.0f   | %4.1f %4.1f  %5.2f %5.2f  %5.2f %5.2f     | %4.1f %4.1f  %5.2f "
        "%5.2f  %5.2f %5.2f\n",
        point[0], point[1], p.up.overshoot_deg, o.up.overshoot_deg, p.up.settling_s,
        o.up.settling_s, p.up.rise_s, o.up.rise_s, p.down.overshoot_deg, o.down.overshoot_deg,
        p.down.settling_s, o.down.settling_s, p.down.rise_s, o.down.rise_s);
    occ_lower += o.up.overshoot_deg < p.up.overshoot_deg ? 1 : 0;
  }
  std::printf("OCC overshoot lower than PI at %d of 8 points\n", occ_lower);
  EXPECT_GE(occ_lower, 6);
}

}  // namespace
}  // namespace vvt::sim
