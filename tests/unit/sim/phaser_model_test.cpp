// The simulated phaser on its own: validation, determinism, open-loop behaviour (paper Figs. 4-5).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "sim_test_support.hpp"
#include "vvt/error.hpp"
#include "vvt/sim/experiment_runner.hpp"
#include "vvt/sim/phaser_model.hpp"

namespace vvt::sim {
namespace {

TEST(PhaserModel, RejectsBadParametersAndOperatingPoints) {
  PhaserParameters p;
  p.internal_step_s = 0.001;
  EXPECT_THROW(PhaserModel{p}, InvalidArgument);
  EXPECT_THROW(PhaserModel({}, {.rpm = 500.0}), InvalidArgument);
  EXPECT_THROW(PhaserModel({}, {.rpm = 1500.0, .oil_psi = 90.0}), InvalidArgument);
  EXPECT_THROW(PhaserModel({}, {}, 1, 31.0), InvalidArgument);
  PhaserModel m;
  EXPECT_THROW(m.set_command(NAN), InvalidArgument);
  EXPECT_THROW(m.set_operating_point({.rpm = 3500.0}), InvalidArgument);
  EXPECT_THROW(m.steps_for(-1.0), InvalidArgument);
}

TEST(PhaserModel, CommandMapsToDutyAndIsClamped) {
  PhaserModel m;
  m.set_command(0.0);
  EXPECT_DOUBLE_EQ(m.duty_percent(), 1.0);
  m.set_command(5.0);
  EXPECT_DOUBLE_EQ(m.duty_percent(), 99.0);
  m.set_command(2.5);
  EXPECT_DOUBLE_EQ(m.duty_percent(), 50.0);
  m.set_command(7.0);
  EXPECT_DOUBLE_EQ(m.command(), 5.0);
}

TEST(PhaserModel, CamEventsFourPerEngineCycleOffTheTickGrid) {
  for (double rpm : {900.0, 1000.0, 1500.0, 3000.0}) {
    PhaserModel m({}, {.rpm = rpm}, 1, 10.0);
    std::vector<double> times;
    m.set_command(2.6);
    m.advance(2.0, [&](const CamMeasurement& c) { times.push_back(c.time_s); });
    const double expected = 120.0 / rpm / 4.0;  // 20 ms at 1500 rpm, 33.3 ms at 900 rpm
    ASSERT_GT(times.size(), 10u);
    const double mean_spacing =
        (times.back() - times.front()) / static_cast<double>(times.size() - 1);
    EXPECT_NEAR(mean_spacing, expected, 0.02 * expected) << rpm;
    if (rpm == 900.0) {
      bool off_grid = false;
      for (double t : times) off_grid |= std::abs(t / 0.005 - std::round(t / 0.005)) > 1e-6;
      EXPECT_TRUE(off_grid);
    }
  }
}

TEST(PhaserModel, MeasurementsHaveOneDegreeResolution) {
  PhaserModel m({}, {}, 3, 12.0);
  m.set_command(2.6);
  int count = 0;
  m.advance(1.0, [&](const CamMeasurement& c) {
    EXPECT_DOUBLE_EQ(c.phase_deg, std::round(c.phase_deg));
    ++count;
  });
  EXPECT_EQ(count, 50);  // 1 s at 1500 rpm: 12.5 cycles x 4
}

TEST(PhaserModel, StaysWithinTravelWithEndStops) {
  PhaserModel m({}, {}, 5, 0.0);
  m.set_command(5.0);
  for (int i = 0; i < 8000; ++i) {
    m.step();
    ASSERT_GE(m.phase_deg(), 0.0);
    ASSERT_LE(m.phase_deg(), 30.0);
  }
  EXPECT_NEAR(m.phase_deg(), 30.0, 1.0);
  m.set_command(0.0);
  m.advance(3.0, [](const CamMeasurement&) {});
  EXPECT_NEAR(m.phase_deg(), 0.0, 1.0);
}

TEST(PhaserModel, SameSeedSameOutputBitForBit) {
  ExperimentPlan plan;
  plan.kind = PrbsIdPlan{.prbs_order = 9, .settle_s = 0.5};
  SimulationSetup setup;
  setup.seed = 42;
  const auto a = run_experiment(plan, setup);
  const auto b = run_experiment(plan, setup);
  ASSERT_EQ(a.record.y.size(), b.record.y.size());
  EXPECT_EQ(0, std::memcmp(a.record.y.data(), b.record.y.data(),
                           sizeof(double) * static_cast<std::size_t>(a.record.y.size())));
  EXPECT_EQ(0, std::memcmp(a.record.y_time.data(), b.record.y_time.data(),
                           sizeof(double) * static_cast<std::size_t>(a.record.y.size())));
  EXPECT_EQ(0, std::memcmp(a.record.u.data(), b.record.u.data(),
                           sizeof(double) * static_cast<std::size_t>(a.record.u.size())));
  setup.seed = 43;
  const auto c = run_experiment(plan, setup);
  EXPECT_FALSE(c.record.y.size() == a.record.y.size() && c.record.y == a.record.y);
}

TEST(PhaserModel, OperatingPointChangesWhileRunning) {
  PhaserModel m({}, {.rpm = 1500.0}, 1, 10.0);
  m.set_command(2.6);
  std::vector<double> times;
  m.advance(1.0, [&](const CamMeasurement& c) { times.push_back(c.time_s); });
  m.set_operating_point({.rpm = 3000.0, .oil_psi = 40.0, .oil_temp_c = 60.0});
  const std::size_t before = times.size();
  m.advance(1.0, [&](const CamMeasurement& c) { times.push_back(c.time_s); });
  EXPECT_EQ(before, 50u);
  EXPECT_NEAR(static_cast<double>(times.size() - before), 100.0, 1.0);
}

// 95 % settling of an open-loop step on the cycle-averaged measured phase.
double open_loop_settling(double v0, double v1, double& delta) {
  ExperimentPlan plan;
  plan.kind = OpenLoopPlan{.volts = {v0, v1}, .switch_times_s = {3.0}, .duration_s = 6.0};
  SimulationSetup setup;
  setup.initial_phase_deg = v0 > 2.5 ? 30.0 : 0.0;
  const auto result = run_experiment(plan, setup);
  const auto avg = testing::cycle_average(result.record);
  double initial = 0.0, final_value = 0.0;
  int ni = 0, nf = 0;
  for (std::size_t i = 0; i < avg.t.size(); ++i) {
    if (avg.t[i] > 2.0 && avg.t[i] < 3.0) initial += avg.y[i], ++ni;
    if (avg.t[i] > 5.0) final_value += avg.y[i], ++nf;
  }
  initial /= ni;
  final_value /= nf;
  delta = final_value - initial;
  const auto m = testing::step_metrics(avg, 3.0, 6.0, initial, final_value, 0.05 * std::abs(delta));
  return m.settling_s;
}

TEST(PhaserModelAcceptance, OpenLoopStepsSettleLikeFig4) {
  double rise_delta = 0.0, fall_delta = 0.0;
  const double advance = open_loop_settling(0.0, 5.0, rise_delta);
  const double retard = open_loop_settling(5.0, 0.0, fall_delta);
  std::printf(
      "open-loop 95%% settling at 1500 rpm / 60 psi: 0->5 V %.3f s (%.1f deg), "
      "5->0 V %.3f s (%.1f deg)\n",
      advance, rise_delta, retard, fall_delta);
  EXPECT_GT(rise_delta, 27.0);
  EXPECT_LT(fall_delta, -27.0);
  EXPECT_GE(advance, 0.5 * 0.6);
  EXPECT_LE(advance, 0.5 * 1.4);
  EXPECT_GE(retard, 1.0 * 0.6);
  EXPECT_LE(retard, 1.0 * 1.4);
}

TEST(PhaserModelAcceptance, ConstantInputsGiveAlmostBinaryStatesWithHysteresis) {
  PhaserModel m({}, {}, 11, 0.0);
  std::vector<double> up(51), down(51);
  auto steady = [&](double volts) {
    m.set_command(volts);
    m.advance(4.0, [](const CamMeasurement&) {});
    double sum = 0.0;
    int n = 0;
    m.advance(1.0, [&](const CamMeasurement& c) { sum += c.phase_deg, ++n; });
    return sum / n;
  };
  for (int i = 0; i <= 50; ++i) up[i] = steady(0.1 * i);
  for (int i = 50; i >= 0; --i) down[i] = steady(0.1 * i);
  int near_stop = 0;
  double hysteresis_area = 0.0;
  std::printf("V    up   down\n");
  for (int i = 0; i <= 50; ++i) {
    for (double phase : {up[i], down[i]}) near_stop += (phase <= 2.0 || phase >= 28.0) ? 1 : 0;
    hysteresis_area += (down[i] - up[i]) * 0.1;
    if (up[i] > 2.0 && up[i] < 28.0) std::printf("%.1f %5.1f %5.1f\n", 0.1 * i, up[i], down[i]);
    if (down[i] > 2.0 && down[i] < 28.0 && !(up[i] > 2.0 && up[i] < 28.0)) {
      std::printf("%.1f %5.1f %5.1f\n", 0.1 * i, up[i], down[i]);
    }
  }
  std::printf("near an end stop: %d of 102; hysteresis area %.2f deg V\n", near_stop,
              hysteresis_area);
  EXPECT_GE(near_stop, 82);  // >= 80 % of 102
  // The down sweep stays advanced to lower voltages than the up sweep reached it.
  EXPECT_GT(hysteresis_area, 0.3);
  EXPECT_NEAR(up.front(), 0.0, 2.0);
  EXPECT_NEAR(up.back(), 30.0, 2.0);
}

}  // namespace
}  // namespace vvt::sim
