// The Table 3 metrics of the compare job on a step test with a known response: a first-order lag
// y = from + (to - from)(1 - exp(-(t - t0)/tau)) after each step, sampled at cam events, gives
// closed forms for the 10-90 % rise time (tau ln 9), the settling time into a band b
// (tau ln(|to - from| / b)) and no overshoot; an added overshoot bump is measured as its height.

#include <gtest/gtest.h>

#include <cmath>

#include "comparison_report.hpp"
#include "problem.hpp"

namespace vvt::server {
namespace {

constexpr double kTick = 0.005, kCam = 0.02, kHold = 4.0, kTau = 0.25;

double level_at(double t, const std::vector<double>& steps, double bump) {
  const int i = std::min(static_cast<int>(t / kHold), static_cast<int>(steps.size()) - 1);
  if (i == 0) return steps[0];
  const double s = t - i * kHold, from = steps[i - 1], to = steps[i];
  // The bump: a Gaussian pulse centred 1 s after the step, in the direction of the step.
  const double sign = to > from ? 1.0 : -1.0;
  return from + (to - from) * (1 - std::exp(-s / kTau)) +
         sign * bump * std::exp(-std::pow((s - 1.0) / 0.05, 2));
}

ident::MultirateRecord step_record(const std::vector<double>& steps, double bump) {
  ident::MultirateRecord rec;
  rec.input_period_s = kTick;
  const auto ticks = static_cast<Eigen::Index>(std::lround(steps.size() * kHold / kTick));
  rec.r.resize(ticks);
  rec.u.resize(ticks);
  for (Eigen::Index k = 0; k < ticks; ++k) {
    const double t = k * kTick;
    rec.r[k] = steps[std::min<std::size_t>(static_cast<std::size_t>(t / kHold), steps.size() - 1)];
    rec.u[k] = 2.5 + 0.05 * (rec.r[k] - level_at(t, steps, bump));  // a P controller's command
  }
  const auto n = static_cast<Eigen::Index>(std::lround(steps.size() * kHold / kCam));
  rec.y_time.resize(n);
  rec.y.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    rec.y_time[i] = i * kCam + 0.001;  // cam events between ticks
    rec.y[i] = level_at(rec.y_time[i], steps, bump);
  }
  return rec;
}

TEST(CompareMetrics, FirstOrderStepsMatchTheirClosedForms) {
  const CompareOptions o;  // band 1 deg
  const nlohmann::json m = step_test_metrics(step_record({0, 20, 0}, 0.0), {0, 20, 0}, kHold, o);
  for (const char* side : {"advance", "retard"}) {
    SCOPED_TRACE(side);
    const auto& s = m[side];
    ASSERT_TRUE(s.is_object()) << m.dump();
    EXPECT_NEAR(s["overshoot_deg"].get<double>(), 0.0, 1e-12);
    // Sampled every 20 ms and interpolated linearly: within a small fraction of one sample.
    EXPECT_NEAR(s["rise_s"].get<double>(), kTau * std::log(9.0), 2e-3);
    EXPECT_TRUE(s["settled"].get<bool>());
    EXPECT_NEAR(s["settling_s"].get<double>(), kTau * std::log(20.0), 2e-3);
    EXPECT_GT(s["effort_vs"].get<double>(), 0.0);
  }
}

TEST(CompareMetrics, AnOvershootIsMeasuredAsItsHeightOnEitherSide) {
  const CompareOptions o;
  const double bump = 3.0;  // on a lag that is at 20 (1 - e^-4) ~ 19.63 deg by then
  const ident::MultirateRecord rec = step_record({0, 20, 0}, bump);
  const nlohmann::json m = step_test_metrics(rec, {0, 20, 0}, kHold, o);
  for (const char* side : {"advance", "retard"}) {
    SCOPED_TRACE(side);
    // The largest excursion past the target among the samples after that step.
    const bool advance = std::string(side) == "advance";
    const double t0 = advance ? kHold : 2 * kHold;
    double peak = 0.0;
    for (Eigen::Index i = 0; i < rec.y.size(); ++i) {
      if (rec.y_time[i] >= t0 && rec.y_time[i] < t0 + kHold) {
        peak = std::max(peak, advance ? rec.y[i] - 20.0 : -rec.y[i]);
      }
    }
    EXPECT_GT(peak, 2.5);
    EXPECT_DOUBLE_EQ(m[side]["overshoot_deg"].get<double>(), peak);
    // Out of the band at the bump, so it settles only after it.
    EXPECT_GT(m[side]["settling_s"].get<double>(), 1.0);
  }
}

TEST(CompareMetrics, AResponseThatNeverSettlesHasNoSettlingTime) {
  const CompareOptions o;
  // Stuck at 14 deg after the advance: neither the band around 20 nor 90 % (18 deg) is reached.
  ident::MultirateRecord rec = step_record({0, 20, 0}, 0.0);
  for (Eigen::Index i = 0; i < rec.y.size(); ++i) {
    if (rec.y_time[i] > kHold) rec.y[i] = 14.0;  // stuck short of the target
  }
  const nlohmann::json m = step_test_metrics(rec, {0, 20, 0}, kHold, o);
  EXPECT_FALSE(m["advance"]["settled"].get<bool>());
  EXPECT_TRUE(m["advance"]["settling_s"].is_null());
  EXPECT_TRUE(m["advance"]["rise_s"].is_null());  // 90 % never reached
}

TEST(CompareMetrics, AFlatPlanHasNoTransitions) {
  const nlohmann::json m =
      step_test_metrics(step_record({5, 5, 5}, 0.0), {5, 5, 5}, kHold, CompareOptions{});
  EXPECT_TRUE(m["advance"].is_null());
  EXPECT_TRUE(m["retard"].is_null());
}

TEST(CompareMetrics, OptionsAreCheckedNamingTheField) {
  EXPECT_EQ(compare_options({{"settling_band_deg", 0.5}}).settling_band_deg, 0.5);
  try {
    compare_options({{"effort_window_s", -1}});
    FAIL();
  } catch (const Problem& p) {
    EXPECT_EQ(p.field(), "params.effort_window_s");
  }
  EXPECT_THROW(compare_options({{"nope", 1}}), Problem);
}

}  // namespace
}  // namespace vvt::server
