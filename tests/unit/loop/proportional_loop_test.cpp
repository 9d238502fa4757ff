// The specialised P loop against the engine it stands in for: run(LinearPlant, ProportionalLaw)
// without a sensor, at the tick grid, off it (900 rpm: 33.3 ms against 5 ms) and with irregular
// instants, for a strictly proper and a biproper plant; and the slot rule at tick boundaries.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "vvt/error.hpp"
#include "vvt/loop/linear_plant.hpp"
#include "vvt/loop/loop_simulation.hpp"
#include "vvt/loop/proportional_loop.hpp"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using namespace vvt::loop;

// (b1 s + b0) / (s^2 + a1 s + a0) in controllable form, plus d.
vvt::lti::StateSpace second_order(double a1, double a0, double b1, double b0, double d) {
  vvt::lti::StateSpace s;
  s.a = MatrixXd(2, 2);
  s.a << -a1, -a0, 1.0, 0.0;
  s.b = MatrixXd(2, 1);
  s.b << 1.0, 0.0;
  s.c = MatrixXd(1, 2);
  s.c << b1 - d * a1, b0 - d * a0;
  s.d = MatrixXd::Constant(1, 1, d);
  return s;
}

VectorXd engine(const vvt::lti::StateSpace& plant, double kp, const VectorXd& r,
                const std::vector<double>& times, double ts) {
  LinearPlant bench(plant, ts, times, Sensor{}, 0.0, VectorXd::Zero(plant.order()), 0.0);
  ProportionalLaw law(kp, 0.0);
  RunOptions o;
  o.period_s = ts;
  const Trace trace = run(bench, law, r, o);
  VectorXd y(static_cast<Eigen::Index>(trace.measurements.size()));
  for (Eigen::Index j = 0; j < y.size(); ++j)
    y(j) = trace.measurements[static_cast<std::size_t>(j)].truth;
  return y;
}

VectorXd prbs_like(Eigen::Index ticks) {
  VectorXd r(ticks);
  unsigned state = 0x5eed;
  for (Eigen::Index k = 0; k < ticks; ++k) {
    if (k % 3 == 0) state = state * 1103515245u + 12345u;
    r(k) = (state >> 16) & 1u ? 12.0 : -12.0;
  }
  return r;
}

void expect_same_as_engine(const vvt::lti::StateSpace& plant, const std::vector<double>& times,
                           Eigen::Index ticks) {
  const double ts = 0.005, kp = 0.1;
  const VectorXd r = prbs_like(ticks);
  const VectorXd expected = engine(plant, kp, r, times, ts);
  ProportionalLoop loop(
      Eigen::Map<const VectorXd>(times.data(), static_cast<Eigen::Index>(times.size())), ts, ticks);
  VectorXd y;
  loop.simulate(plant, kp, r, y);
  ASSERT_EQ(y.size(), expected.size());
  const double scale = expected.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 1.0);
  EXPECT_LT((y - expected).cwiseAbs().maxCoeff(), 1e-9 * scale);
}

std::vector<double> periodic(double period, double phase, Eigen::Index ticks, double ts) {
  std::vector<double> t;
  for (int j = 0;; ++j) {
    double v = phase + j * period;
    const double k = std::round(v / ts);
    if (std::abs(v - k * ts) < 1e-9 * ts) v = k * ts;  // as simulate_prbs_experiment snaps
    if (!(v < static_cast<double>(ticks) * ts)) break;
    t.push_back(v);
  }
  return t;
}

TEST(ProportionalLoop, EqualsTheEngineOnTheTickGrid) {
  for (int ratio : {1, 2, 3, 4, 8}) {
    SCOPED_TRACE(ratio);
    expect_same_as_engine(second_order(7.615, 20.67, -0.06, 647.2, 0.0),
                          periodic(ratio * 0.005, 0.0, 3000, 0.005), 3000);
  }
}

TEST(ProportionalLoop, EqualsTheEngineOffTheGridAndBiproper) {
  expect_same_as_engine(second_order(7.615, 20.67, -0.06, 647.2, 0.0),
                        periodic(1.0 / 30.0, 0.0, 3000, 0.005), 3000);
  expect_same_as_engine(second_order(21.0, 20.0, 3.0, 800.0, 0.5),
                        periodic(1.0 / 30.0, 0.0021, 3000, 0.005), 3000);
  // Irregular instants: every offset distinct.
  std::vector<double> t;
  for (double v = 0.0013; v < 2999 * 0.005; v += 0.0171 + 0.004 * std::sin(v * 7.0)) t.push_back(v);
  expect_same_as_engine(second_order(3.0, 9.0, 0.0, 180.0, 0.0), t, 3000);
}

TEST(ProportionalLoop, SlotsFollowTheEnginesTickComparison) {
  const double ts = 0.005;
  VectorXd times(4);
  times << 0.0, 4 * ts, 4 * ts + 1e-6, 0.0375;
  const auto slots = measurement_slots(times, ts, 10);
  EXPECT_TRUE(slots[0].at_tick);
  EXPECT_EQ(slots[1].tick, 4);
  EXPECT_TRUE(slots[1].at_tick);
  EXPECT_EQ(slots[2].tick, 4);
  EXPECT_FALSE(slots[2].at_tick);
  EXPECT_NEAR(slots[2].offset_s, 1e-6, 1e-15);
  EXPECT_EQ(slots[3].tick, 7);
  EXPECT_THROW(measurement_slots(times, ts, 7), vvt::InvalidArgument);
  VectorXd back(2);
  back << 0.01, 0.005;
  EXPECT_THROW(measurement_slots(back, ts, 10), vvt::InvalidArgument);
}

}  // namespace
