// The loop engine against closed forms and the properties that must hold exactly: the discrete
// closed-loop recurrence, the multirate hold (a measurement is used from the next tick, and held
// until the next one), the exact ZOH output between ticks, absolute quantisation, the record's
// window, and the refusal of bad input.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "vvt/error.hpp"
#include "vvt/loop/linear_plant.hpp"
#include "vvt/loop/loop_simulation.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using namespace vvt::loop;

vvt::lti::StateSpace first_order_discrete(double a, double b, double ts) {
  return {MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, b), MatrixXd::Ones(1, 1),
          MatrixXd::Zero(1, 1), ts};
}

// K / (tau s + 1) as x' = -x / tau + K u / tau, y = x.
vvt::lti::StateSpace first_order_continuous(double gain, double tau) {
  return {MatrixXd::Constant(1, 1, -1.0 / tau), MatrixXd::Constant(1, 1, gain / tau),
          MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1), 0.0};
}

std::vector<double> every_tick(int ticks, int ratio, double ts) {
  std::vector<double> t;
  for (int i = 0; i < ticks; i += ratio) t.push_back(i * ts);
  return t;
}

TEST(LoopSimulation, MeasuredEveryTickItIsTheDiscreteClosedLoopRecurrence) {
  const double a = 0.9, b = 0.5, kp = 0.3, r = 2.0, ts = 0.01;
  const int n = 60;
  LinearPlant plant(first_order_discrete(a, b, ts), ts, every_tick(n, 1, ts), {}, 0.0,
                    VectorXd::Zero(1), 0.0);
  ProportionalLaw law(kp, 0.0);
  RunOptions o;
  o.period_s = ts;
  const Trace tr = run(plant, law, VectorXd::Constant(n, r), o);
  double y = 0.0;
  for (int k = 0; k < n; ++k) {
    EXPECT_DOUBLE_EQ(tr.y(k), y) << k;
    EXPECT_DOUBLE_EQ(tr.held(k), y) << k;  // measured at the tick, before the command
    EXPECT_DOUBLE_EQ(tr.u(k), kp * (r - y)) << k;
    y = a * y + b * kp * (r - y);
  }
  // The closed loop settles where y = a y + b kp (r - y).
  EXPECT_NEAR(tr.y(n - 1), b * kp * r / (1.0 - a + b * kp), 1e-3);
}

TEST(LoopSimulation, AMeasurementIsHeldUntilTheNextOneEveryRatioTicks) {
  const double ts = 0.005;
  const int n = 40, ratio = 3;
  LinearPlant plant(first_order_discrete(0.95, 0.2, ts), ts, every_tick(n, ratio, ts), {}, 0.0,
                    VectorXd::Zero(1), 0.0);
  ProportionalLaw law(0.4, 0.0);
  RunOptions o;
  o.period_s = ts;
  const Trace tr = run(plant, law, VectorXd::Constant(n, 10.0), o);
  for (int k = 0; k < n; ++k) {
    const int last_measured = k - k % ratio;
    EXPECT_DOUBLE_EQ(tr.held(k), tr.y(last_measured)) << k;
  }
  ASSERT_EQ(tr.measurements.size(), static_cast<std::size_t>((n + ratio - 1) / ratio));
  for (std::size_t j = 0; j < tr.measurements.size(); ++j) {
    EXPECT_DOUBLE_EQ(tr.measurements[j].t, static_cast<double>(j * ratio) * ts);
    EXPECT_DOUBLE_EQ(tr.measurements[j].truth, tr.y(static_cast<Eigen::Index>(j) * ratio));
  }
}

TEST(LoopSimulation, AnOffGridMeasurementSeesTheExactOutputAndIsUsedFromTheNextTick) {
  // Constant command u = u_ff (kp = 0): y(t) = K u (1 - exp(-t / tau)) from rest.
  const double gain = 3.0, tau = 0.02, ts = 0.005, u = 1.5;
  const std::vector<double> times = {0.0025, 0.0133, 0.0301};
  LinearPlant plant(first_order_continuous(gain, tau), ts, times, {}, 0.0, VectorXd::Zero(1), 0.0);
  ProportionalLaw law(0.0, u);
  RunOptions o;
  o.period_s = ts;
  o.initial_held = -7.0;  // nothing measured yet
  const Trace tr = run(plant, law, VectorXd::Zero(8), o);
  ASSERT_EQ(tr.measurements.size(), times.size());
  for (std::size_t j = 0; j < times.size(); ++j) {
    const double exact = gain * u * (1.0 - std::exp(-times[j] / tau));
    EXPECT_NEAR(tr.measurements[j].truth, exact, 1e-13 * gain * u) << j;
    EXPECT_DOUBLE_EQ(tr.measurements[j].t, times[j]);
  }
  // 0.0025 lies inside the first period: tick 0 still holds the initial value, tick 1 has it.
  EXPECT_DOUBLE_EQ(tr.held(0), -7.0);
  EXPECT_DOUBLE_EQ(tr.held(1), tr.measurements[0].measured);
  EXPECT_DOUBLE_EQ(tr.held(2), tr.measurements[0].measured);
  EXPECT_DOUBLE_EQ(tr.held(3), tr.measurements[1].measured);  // 0.0133 in (0.010, 0.015)
  EXPECT_DOUBLE_EQ(tr.held(7), tr.measurements[2].measured);  // 0.0301 in (0.030, 0.035)
}

TEST(LoopSimulation, TheSensorQuantisesTheAbsoluteOutput) {
  const double ts = 0.01;
  Sensor s;
  s.quantization = 1.0;
  s.offset = 14.3;  // the operating point: y = 0 reads 14 deg absolute, i.e. -0.3
  LinearPlant plant(first_order_discrete(0.0, 1.0, ts), ts, every_tick(6, 1, ts), s, 0.0,
                    VectorXd::Zero(1), 0.0);
  OpenLoopLaw law;  // y(k+1) = u(k)
  RunOptions o;
  o.period_s = ts;
  VectorXd u(6);
  u << 0.0, 0.2, 0.3, 0.71, -0.8, 2.4;
  const Trace tr = run(plant, law, u, o);
  for (std::size_t j = 0; j < tr.measurements.size(); ++j) {
    const double y = tr.measurements[j].truth;
    EXPECT_DOUBLE_EQ(tr.measurements[j].measured, std::round(y + 14.3) - 14.3) << j;
  }
  EXPECT_DOUBLE_EQ(tr.measurements[0].measured, 14.0 - 14.3);
}

TEST(LoopSimulation, SettleTicksAreNotRecordedAndTheRecordStartsAtZero) {
  const double ts = 0.005;
  LinearPlant plant(first_order_discrete(0.9, 0.1, ts), ts, every_tick(100, 2, ts), {}, 0.0,
                    VectorXd::Zero(1), 0.0);
  ProportionalLaw law(1.0, 0.0);
  RunOptions o;
  o.period_s = ts;
  o.settle_ticks = 10;
  o.settle_reference = 5.0;
  int calls = 0;
  double time_at_start = -1.0;
  o.on_record_start = [&] {
    ++calls;
    time_at_start = plant.time();
  };
  const Trace tr = run(plant, law, VectorXd::Constant(20, 1.0), o);
  EXPECT_EQ(calls, 1);
  EXPECT_DOUBLE_EQ(time_at_start, 10 * ts);
  ASSERT_EQ(tr.r.size(), 20);
  EXPECT_DOUBLE_EQ(tr.r(0), 1.0);
  EXPECT_GT(tr.y(0), 0.0);  // the settle moved the plant
  ASSERT_FALSE(tr.measurements.empty());
  EXPECT_DOUBLE_EQ(tr.measurements.front().t, 0.0);  // the plant's 0.05 s, from the record start
  for (const Measurement& m : tr.measurements) EXPECT_LT(m.t, 20 * ts);
}

TEST(LoopSimulation, BadInputIsRefusedWithAReason) {
  const double ts = 0.005;
  const auto d = first_order_discrete(0.9, 0.1, ts);
  EXPECT_THROW(LinearPlant(d, 0.01, {}, {}, 0.0, VectorXd::Zero(1), 0.0), vvt::InvalidArgument);
  EXPECT_THROW(LinearPlant(d, ts, {0.0, 0.0025}, {}, 0.0, VectorXd::Zero(1), 0.0),
               vvt::InvalidArgument);  // a discrete plant is measured at ticks only
  EXPECT_THROW(LinearPlant(d, ts, {0.01, 0.005}, {}, 0.0, VectorXd::Zero(1), 0.0),
               vvt::InvalidArgument);  // not increasing
  EXPECT_THROW(LinearPlant(d, ts, {}, {}, 0.0, VectorXd::Zero(2), 0.0), vvt::InvalidArgument);
  LinearPlant plant(d, ts, {}, {}, 0.0, VectorXd::Zero(1), 0.0);
  ProportionalLaw law(1.0, 0.0);
  RunOptions o;
  o.period_s = 0.0;
  EXPECT_THROW((void)run(plant, law, VectorXd::Zero(3), o), vvt::InvalidArgument);
}

}  // namespace
