// End to end (issue 2): closed-loop multirate PRBS experiments simulated on the paper's loop
// (P gain 0.1 V/deg on the held measurement, inverse PRBS order 13, 14 +- 12 deg, 5 ms input, cam
// phase every 20 / 30 ms or 33.3 ms, 1-degree quantisation, measurement noise), identified and
// compared with the true plant's frequency response over 0.1–5 Hz.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "reference_data.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/identify.hpp"
#include "vvt/ident/prbs.hpp"
#include "vvt/ident/synthetic_experiment.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/reduction.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::ident {
namespace {

lti::TransferFunction paper_tf(const std::string& name) {
  const auto tf = vvt::testing::paper_model(name);
  return {tf.num, tf.den, 0.0};
}

// max over 0.1–5 Hz (60 log-spaced points) of |G_model - G_true| / |G_true|.
double max_relative_error(const lti::StateSpace& model, const lti::StateSpace& truth) {
  double worst = 0.0;
  for (double w : lti::log_frequencies_rad(0.1, 5.0, 60)) {
    const std::complex<double> g = lti::frequency_response_siso(truth, w);
    worst = std::max(worst, std::abs(lti::frequency_response_siso(model, w) - g) / std::abs(g));
  }
  return worst;
}

SyntheticExperimentOptions paper_loop(int every_ticks, std::uint64_t seed) {
  SyntheticExperimentOptions o;
  o.output_every_ticks = every_ticks;
  o.quantization_deg = 1.0;
  o.noise_std_deg = 0.2;
  o.seed = seed;
  return o;
}

struct PlantCase {
  const char* model;
  int every_ticks;
};

double identified_error(const PlantCase& c, const SyntheticExperiment& ex, IdentifyMethod method,
                        IdentifyRefinement refine = IdentifyOptions{}.refine) {
  const lti::StateSpace truth = lti::to_state_space(paper_tf(c.model));
  IdentifyOptions o;
  o.method = method;
  o.refine = refine;
  o.order = 2;
  const IdentificationResult r = identify(ex.record, o);
  EXPECT_EQ(r.order, 2);
  EXPECT_TRUE(lti::is_stable(r.open_loop));
  EXPECT_EQ(r.q, 15 * c.every_ticks);
  // The simulated closed-loop output is as close to the measurement as the sensor allows: its
  // NRMSE stays near the floor set by quantisation and noise (measured against the true output).
  const double floor =
      (ex.record.y - ex.y_true).norm() / (ex.record.y.array() - ex.record.y.mean()).matrix().norm();
  std::printf("[fit] closed-loop output NRMSE %.4f (sensor floor %.4f), Markov NRMSE %.4f\n",
              r.fit.closed_loop_output_nrmse, floor, r.fit.markov_nrmse);
  EXPECT_LT(r.fit.closed_loop_output_nrmse, 1.5 * floor);
  return max_relative_error(r.open_loop_continuous, truth);
}

SyntheticExperiment experiment(const PlantCase& c, std::uint64_t seed) {
  return simulate_prbs_experiment(lti::to_state_space(paper_tf(c.model)),
                                  paper_loop(c.every_ticks, seed));
}

class SecondOrderPlants : public ::testing::TestWithParam<PlantCase> {};

TEST_P(SecondOrderPlants, DefaultMethodWithinTenPercent) {
  const PlantCase c = GetParam();
  const double err = identified_error(c, experiment(c, 11), IdentifyOptions{}.method);
  std::printf("[accuracy] %s every %d ticks, default (%s): max rel. FR error %.4f\n", c.model,
              c.every_ticks, to_string(IdentifyOptions{}.method), err);
  EXPECT_LT(err, 0.10);
}

// The default method must earn its place: on the same experiments (three seeds, both methods on
// each), the direct method's mean error is no larger than the indirect one's. The cover's models
// are compared: the output-error refinement takes both to the same minimum.
TEST_P(SecondOrderPlants, DefaultDirectMethodIsTheMoreAccurateOnAverage) {
  ASSERT_EQ(IdentifyOptions{}.method, IdentifyMethod::direct);
  const PlantCase c = GetParam();
  double direct = 0.0, indirect = 0.0;
  for (std::uint64_t seed : {11, 12, 13}) {
    const SyntheticExperiment ex = experiment(c, seed);
    direct += identified_error(c, ex, IdentifyMethod::direct, IdentifyRefinement::none) / 3.0;
    indirect += identified_error(c, ex, IdentifyMethod::indirect, IdentifyRefinement::none) / 3.0;
  }
  std::printf("[accuracy] %s every %d ticks, mean of 3 seeds: direct %.4f  indirect %.4f\n",
              c.model, c.every_ticks, direct, indirect);
  EXPECT_LE(direct, indirect);
}

INSTANTIATE_TEST_SUITE_P(Paper, SecondOrderPlants,
                         ::testing::Values(PlantCase{"G_nominal_eq25", 4},
                                           PlantCase{"G_nominal_eq25", 6}, PlantCase{"G1500_2", 4},
                                           PlantCase{"G1500_2", 6}, PlantCase{"G1000_2", 4},
                                           PlantCase{"G1000_2", 6}));

TEST(Identify, OffGridMeasurementsAt900Rpm) {
  // 900 rpm: one cam event every 33.3 ms, i.e. 6.67 ticks; instants fall between ticks.
  const lti::StateSpace truth = lti::to_state_space(paper_tf("G_nominal_eq25"));
  SyntheticExperimentOptions so = paper_loop(0, 5);
  so.output_period_s = 1.0 / 30.0;
  const SyntheticExperiment ex = simulate_prbs_experiment(truth, so);
  IdentifyOptions o;
  o.order = 2;
  const IdentificationResult r = identify(ex.record, o);
  const double err = max_relative_error(r.open_loop_continuous, truth);
  std::printf("[accuracy] G_nominal_eq25 at 33.3 ms (off grid): %.4f\n", err);
  EXPECT_LT(err, 0.10);
}

TEST(Identify, IndirectEstimatesTheOperatingPointWithTheResponse) {
  // Three periods of an order-11 inverse PRBS after a 2 s settled lead-in at N = 4 (even: y_op
  // does not cancel from the correlations). The indirect method always solves least squares with
  // the constant column, so the operating point is estimated with the response, whatever N.
  const lti::StateSpace truth = lti::to_state_space(paper_tf("G_nominal_eq25"));
  SyntheticExperimentOptions so = paper_loop(4, 9);
  so.prbs = {11, 12.0, 1, 3};
  so.lead_in_s = 2.0;
  const SyntheticExperiment ex = simulate_prbs_experiment(truth, so);
  IdentifyOptions o;
  o.method = IdentifyMethod::indirect;
  o.order = 2;
  const IdentificationResult r = identify(ex.record, o);
  EXPECT_EQ(r.fit.estimator, "least-squares");
  EXPECT_GT(r.fit.estimator_condition, 1.0);
  EXPECT_LT(r.fit.estimator_condition, 10.0);  // the inverse PRBS regressors: near orthogonal
  // Typed warnings: N = 4 makes the indirect loop periodic (no operating-point warning: it is
  // estimated, not measured on the lead-in).
  std::vector<std::string> codes;
  for (const auto& w : r.warnings) {
    codes.emplace_back(to_string(w.code));
    EXPECT_FALSE(w.message.empty());
  }
  ASSERT_FALSE(codes.empty());
  EXPECT_EQ(codes.front(), "indirect_periodic_loop");
  EXPECT_NEAR(r.output_offset, 14.0, 0.05);
  const double err = max_relative_error(r.open_loop_continuous, truth);
  std::printf("[accuracy] indirect, least squares with the constant (nb 11, 3 periods): %.4f\n",
              err);
  EXPECT_LT(err, 0.10);
}

// Issue 14: typed diagnostics. The direct method's residual on the paper's loop is not
// correlated with the excitation; a first-order model of the second-order plant misses part of
// the excitation's effect, and the cross-correlation test says so with a typed warning.
TEST(Identify, DiagnosticsTestTheResidual) {
  const lti::StateSpace truth = lti::to_state_space(paper_tf("G_nominal_eq25"));
  SyntheticExperimentOptions so = paper_loop(4, 2);
  so.prbs = {11, 12.0, 1, 3};
  so.quantization_deg = 0.0;
  so.noise_std_deg = 0.3;
  const SyntheticExperiment ex = simulate_prbs_experiment(truth, so);
  IdentifyOptions o;
  o.order = 2;
  const IdentificationResult direct = identify(ex.record, o);
  const IdentifyDiagnostics& d = direct.diagnostics;
  EXPECT_EQ(d.confidence, 0.99);
  EXPECT_EQ(d.estimator_condition, direct.fit.estimator_condition);
  EXPECT_EQ(d.estimator_solver, "lu");
  EXPECT_EQ(d.eigenvalue_gap_ratio, direct.fit.eigenvalue_gap_ratio);
  EXPECT_EQ(d.pole_radius, direct.fit.max_pole_magnitude);
  EXPECT_GT(d.closed_loop_pole_radius, 0.95);
  EXPECT_LT(d.closed_loop_pole_radius, 1.0);
  EXPECT_GT(d.residual_samples, 2500);
  EXPECT_EQ(d.whiteness.lags, 20);
  EXPECT_EQ(d.cross_correlation.lags, 20);
  std::printf("[diagnostics] direct: whiteness Q %.1f / %.1f, cross Q %.1f / %.1f\n",
              d.whiteness.statistic, d.whiteness.threshold, d.cross_correlation.statistic,
              d.cross_correlation.threshold);
  EXPECT_TRUE(d.cross_correlation.passed);
  // Not white even for the right model: the residual is the closed-loop output error, and the
  // measurement noise recirculates through the P controller (S v, coloured by the loop). The
  // test reports it (as `resid` does for an output-error model); a wrong model is far worse.
  EXPECT_GT(d.whiteness.statistic, 0.0);

  o.order = 1;
  const IdentificationResult low = identify(ex.record, o);
  const IdentifyDiagnostics& dl = low.diagnostics;
  std::printf("[diagnostics] order 1: whiteness Q %.1f / %.1f, cross Q %.1f / %.1f\n",
              dl.whiteness.statistic, dl.whiteness.threshold, dl.cross_correlation.statistic,
              dl.cross_correlation.threshold);
  EXPECT_FALSE(dl.cross_correlation.passed);
  EXPECT_GT(dl.whiteness.statistic, 10.0 * d.whiteness.statistic);
  EXPECT_GT(dl.cross_correlation.max_abs_correlation, dl.cross_correlation.correlation_band);
  bool warned = false;
  for (const auto& w : low.warnings) {
    warned = warned || w.code == IdentifyWarningCode::residual_correlated_with_excitation;
  }
  EXPECT_TRUE(warned);
  for (const auto& w : direct.warnings) {
    EXPECT_NE(w.code, IdentifyWarningCode::residual_correlated_with_excitation) << w.message;
  }
  o.test_confidence = 1.0;
  EXPECT_THROW(identify(ex.record, o), InvalidArgument);
}

TEST(Identify, FourthOrderResonanceAndItsRemoval) {
  const lti::StateSpace truth = lti::to_state_space(paper_tf("G1500_4"));
  const SyntheticExperiment ex = simulate_prbs_experiment(truth, paper_loop(4, 3));
  IdentifyOptions o;
  o.order = 4;
  const IdentificationResult full = identify(ex.record, o);
  // The identified model's oscillatory pair nearest 12.26 Hz (natural frequency |s| / 2 pi).
  const Eigen::VectorXcd p = lti::poles(full.open_loop_continuous);
  double best = 0.0;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const double f = std::abs(p(i)) / (2.0 * M_PI);
    if (std::abs(p(i).imag()) > 1.0 && std::abs(f - 12.26) < std::abs(best - 12.26)) best = f;
  }
  std::printf("[accuracy] G1500_4 resonance identified at %.3f Hz (true 12.26)\n", best);
  EXPECT_NEAR(best, 12.26, 0.03 * 12.26);

  o.remove_mode_hz = 12.26;
  const IdentificationResult reduced = identify(ex.record, o);
  ASSERT_TRUE(reduced.removed_mode_hz.has_value());
  EXPECT_EQ(reduced.open_loop_continuous.order(), 2);
  // Reference: the true G1500_4 with its resonant pair removed the same way (modal truncation,
  // DC gain kept). The paper's printed G1500_2 is not that model (it comes from a different,
  // noisy identification and its pole/zero deletion), and the full G1500_4 still carries the
  // mode's low-frequency tail, so comparing the reduced model with either would measure the
  // reduction method, not the identification.
  const lti::StateSpace truth_reduced = lti::remove_resonance(truth, 12.26, true).reduced;
  const double err = max_relative_error(reduced.open_loop_continuous, truth_reduced);
  std::printf("[accuracy] G1500_4 with the mode removed vs truth removed the same way: %.4f\n",
              err);
  EXPECT_LT(err, 0.10);
}

TEST(Identify, AutomaticOrderFindsTheSecondOrderPlant) {
  const lti::StateSpace truth = lti::to_state_space(paper_tf("G_nominal_eq25"));
  const SyntheticExperiment ex = simulate_prbs_experiment(truth, paper_loop(4, 2));
  const IdentificationResult r = identify(ex.record, IdentifyOptions{});
  EXPECT_EQ(r.order, 2);
  // The direct method on a clear second-order gap: nothing to warn about.
  EXPECT_TRUE(r.warnings.empty()) << to_string(r.warnings.front().code);
  EXPECT_EQ(r.fit.estimator_solver, "lu");
  EXPECT_GT(r.fit.estimator_condition, 1.0);
  EXPECT_GT(r.eigenvalues.size(), 2);
  EXPECT_GE(r.eigenvalues(0), r.eigenvalues(1));
  EXPECT_GT(r.fit.eigenvalue_gap_ratio, 1.0);
  EXPECT_TRUE(r.open_loop_tf.den.allFinite());
}

// ---- bad input, one test each -------------------------------------------------------------

MultirateRecord small_valid_record() {
  const lti::StateSpace truth = lti::to_state_space(paper_tf("G_nominal_eq25"));
  SyntheticExperimentOptions so = paper_loop(4, 1);
  so.prbs = {11, 12.0, 1, 1};
  return simulate_prbs_experiment(truth, so).record;
}

TEST(IdentifyBadInput, ConstantReferenceIsNoExcitation) {
  MultirateRecord rec = small_valid_record();
  rec.r.setConstant(14.0);
  try {
    identify(rec, {});
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("no excitation"), std::string::npos) << e.what();
  }
}

TEST(IdentifyBadInput, TooFewSamples) {
  MultirateRecord rec = small_valid_record();
  rec.r.conservativeResize(150);
  rec.u.conservativeResize(150);
  const Eigen::Index keep = (rec.y_time.array() < 150 * rec.input_period_s).count();
  rec.y.conservativeResize(keep);
  rec.y_time.conservativeResize(keep);
  EXPECT_THROW(identify(rec, {}), DataError);
}

TEST(IdentifyBadInput, UnusableRateRatio) {
  MultirateRecord rec = small_valid_record();
  // Keep one measurement in 25: every 100 ticks (0.5 s).
  const Eigen::Index n = rec.y.size() / 25;
  Eigen::VectorXd t(n), y(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    t(j) = rec.y_time(25 * j);
    y(j) = rec.y(25 * j);
  }
  rec.y_time = t;
  rec.y = y;
  try {
    identify(rec, {});
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("rate ratio"), std::string::npos) << e.what();
  }
}

TEST(IdentifyBadInput, NonFiniteValue) {
  MultirateRecord rec = small_valid_record();
  rec.u(100) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(identify(rec, {}), DataError);
}

TEST(IdentifyBadInput, ConstantActuatorForTheDirectMethod) {
  MultirateRecord rec = small_valid_record();
  rec.u.setConstant(0.4);
  EXPECT_THROW(identify(rec, {}), DataError);
}

TEST(IdentifyBadInput, ActuatorThatCannotResolveTheImpulseResponse) {
  // u alternates +-1 V: it varies, but lags l and l + 2 of it are the same regressor, so the
  // instrumental-variable equations are singular. The single-precision solve must not hide that:
  // its refinement fails, and the double LU reports the singular equations.
  MultirateRecord rec = small_valid_record();
  for (Eigen::Index k = 0; k < rec.u.size(); ++k) rec.u(k) = k % 2 == 0 ? 1.0 : -1.0;
  try {
    identify(rec, {});
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
}

TEST(IdentifyBadInput, OrderAboveWhatTheDataSupport) {
  MultirateRecord rec = small_valid_record();
  IdentifyOptions o;
  o.markov_count = 6;
  o.order = 6;  // needs q >= 7
  EXPECT_THROW(identify(rec, o), DataError);
}

TEST(IdentifyBadInput, ZeroGain) {
  MultirateRecord rec = small_valid_record();
  IdentifyOptions o;
  o.kp = 0.0;
  EXPECT_THROW(identify(rec, o), InvalidArgument);
}

// The hard-coded choices are options with the old values as defaults (issue 14).
TEST(Identify, WindowChoicesAreOptionsWithThePapersDefaults) {
  const SyntheticExperiment ex = experiment(PlantCase{"G_nominal_eq25", 4}, 3);
  IdentifyOptions o;
  o.order = 2;
  o.refine = IdentifyRefinement::none;
  const IdentificationResult d = identify(ex.record, o);
  EXPECT_EQ(d.q, 60);               // 15 x N
  EXPECT_EQ(d.markov.size(), 300);  // 1.5 s at 5 ms
  o.markov_per_rate = 10;
  o.impulse_length_s = 1.0;
  const IdentificationResult c = identify(ex.record, o);
  EXPECT_EQ(c.q, 40);
  EXPECT_EQ(c.markov.size(), 200);
  o.impulse_length_s = 0.0;
  EXPECT_THROW(identify(ex.record, o), InvalidArgument);
  o = IdentifyOptions{};
  o.covariance = IdentifyCovariance::data;
  o.resonance.min_damping = 0.0;
  EXPECT_THROW(identify(ex.record, o), InvalidArgument);
}

TEST(IdentifyMethod, NamesRoundTrip) {
  EXPECT_EQ(identify_refinement_from_string("oe"), IdentifyRefinement::oe);
  EXPECT_EQ(identify_refinement_from_string("none"), IdentifyRefinement::none);
  EXPECT_STREQ(to_string(IdentifyRefinement::oe), "oe");
  EXPECT_THROW(identify_refinement_from_string("lm"), InvalidArgument);
  EXPECT_EQ(identify_method_from_string("direct"), IdentifyMethod::direct);
  EXPECT_EQ(identify_method_from_string("indirect"), IdentifyMethod::indirect);
  EXPECT_STREQ(to_string(IdentifyMethod::indirect), "indirect");
  EXPECT_THROW(identify_method_from_string("both"), InvalidArgument);
}

}  // namespace
}  // namespace vvt::ident
