// Step metrics: the §6 check values (zeta = 0.5, wn = 1) and the paper's continuous Eq. 25 loops
// (paper-numbers.json "step_metrics_linear_eq25_20deg").

#include "vvt/control/step_metrics.hpp"

#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "reference_data.hpp"
#include "vvt/control/loop_analysis.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/simulate.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace {

using vvt::control::StepMetrics;
using vvt::control::StepMetricsOptions;

vvt::lti::StateSpace tf_ss(const Eigen::VectorXd& num, const Eigen::VectorXd& den) {
  return vvt::lti::to_state_space(vvt::lti::TransferFunction{num, den, 0.0});
}

vvt::lti::StateSpace second_order(double zeta, double wn) {
  return tf_ss(Eigen::VectorXd::Constant(1, wn * wn), Eigen::Vector3d(1.0, 2 * zeta * wn, wn * wn));
}

StepMetrics metrics_of(const vvt::lti::StateSpace& sys, double step, double band, double dt,
                       double duration) {
  const int n = static_cast<int>(duration / dt) + 1;
  const Eigen::VectorXd y = step * vvt::lti::step_response(sys, dt, n).col(0);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, dt * (n - 1));
  StepMetricsOptions o;
  o.y_final = step;
  o.band_deg = band;
  return vvt::control::step_metrics(t, y, Eigen::VectorXd(), o);
}

TEST(StepMetrics, SecondOrderCheckValues) {
  const StepMetrics m = metrics_of(second_order(0.5, 1.0), 1.0, -1.0, 1e-3, 20.0);
  EXPECT_NEAR(m.overshoot_deg, std::exp(-M_PI * 0.5 / std::sqrt(0.75)), 1e-6);
  EXPECT_NEAR(m.overshoot_deg, 0.16303, 5e-6);
  EXPECT_NEAR(m.rise_time_s, 1.6376, 5e-5);
  EXPECT_NEAR(m.settling_time_s, 5.2891, 5e-5);
  EXPECT_DOUBLE_EQ(m.band_deg, 0.05);
  // A 20 deg step with a 1 deg band: same times, overshoot scaled.
  const StepMetrics m20 = metrics_of(second_order(0.5, 1.0), 20.0, 1.0, 1e-3, 20.0);
  EXPECT_NEAR(m20.overshoot_deg, 3.2607, 5e-5);
  EXPECT_NEAR(m20.rise_time_s, 1.6376, 5e-5);
  EXPECT_NEAR(m20.settling_time_s, 5.2891, 5e-5);
  EXPECT_NEAR(m20.overshoot_percent, 16.303, 5e-4);
}

TEST(StepMetrics, EffortMeasuresOnAKnownSignal) {
  // u = 1 on [0, 1), then 0.5: E_abs about u_ss = 0.5 over 2 s is 0.5 * 1 s.
  const int n = 2001;
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, 2.0);
  Eigen::VectorXd u(n), y(n);
  for (int i = 0; i < n; ++i) {
    u(i) = t(i) < 1.0 ? 1.0 : 0.5;
    y(i) = 1.0 - std::exp(-5 * t(i));
  }
  StepMetricsOptions o;
  o.y_final = 1.0;
  o.effort_window_s = 2.0;
  const StepMetrics m = vvt::control::step_metrics(t, y, u, o);
  EXPECT_NEAR(m.u_ss, 0.5, 1e-15);
  EXPECT_NEAR(m.e_abs, 0.5, 2e-3);
  EXPECT_NEAR(m.e_sq, 0.25, 2e-3);
  EXPECT_NEAR(m.int_abs_u, 1.5, 2e-3);
  EXPECT_NEAR(m.total_variation, 0.5, 1e-15);
  EXPECT_NEAR(m.u_peak, 1.0, 1e-15);
  EXPECT_NEAR(m.u_dev_rms, 0.5 * std::sqrt(0.5), 2e-3);
  EXPECT_NEAR(m.overshoot_deg, 0.0, 1e-15);
}

TEST(StepMetrics, NotSettledIsInfiniteAndBadInputThrows) {
  const StepMetrics m = metrics_of(second_order(0.05, 1.0), 1.0, -1.0, 1e-2, 10.0);
  EXPECT_FALSE(m.settled);
  EXPECT_TRUE(std::isinf(m.settling_time_s));
  const Eigen::VectorXd t = Eigen::Vector3d(0, 1, 1);
  StepMetricsOptions o;
  EXPECT_THROW(vvt::control::step_metrics(t, Eigen::Vector3d(0, 1, 1), Eigen::VectorXd(), o),
               vvt::InvalidArgument);
  o.y_final = 0.0;
  EXPECT_THROW(vvt::control::step_metrics(Eigen::Vector3d(0, 1, 2), Eigen::Vector3d(0, 1, 1),
                                          Eigen::VectorXd(), o),
               vvt::InvalidArgument);
}

// Paper Table 3 reproduction on the linear continuous loop with the Eq. 25 plant.
struct Eq25Case {
  const char* controller;   // key in "controllers"
  const char* metrics_key;  // key in "step_metrics_linear_eq25_20deg"
  // Without integral action the loop settles short of the reference; the paper's overshoot is then
  // measured from the loop's own final value (20 T(0)), the §6 option "y_f = final value".
  bool relative_to_final_value = false;
};

void check_eq25(const Eq25Case& c) {
  const auto& ref = vvt::testing::paper_numbers().at("step_metrics_linear_eq25_20deg");
  const double tol = ref.at("tolerance_rel").get<double>();
  const auto& expect = ref.at(c.metrics_key);
  const auto g = vvt::testing::paper_model("G_nominal_eq25");
  const auto k = vvt::testing::paper_controller(c.controller);
  const auto sim = vvt::control::simulate_linear_step(tf_ss(g.num, g.den), tf_ss(k.num, k.den),
                                                      20.0, 10.0, 1e-4);
  StepMetricsOptions o;
  o.y_final = 20.0;
  if (c.relative_to_final_value) {
    const auto cl =
        vvt::control::closed_loop_with_command(tf_ss(g.num, g.den), tf_ss(k.num, k.den));
    o.y_final = 20.0 * (cl.d - cl.c * cl.a.partialPivLu().solve(cl.b))(0, 0);
  }
  o.band_deg = 1.0;
  o.effort_window_s = 3.0;
  const StepMetrics m = vvt::control::step_metrics(sim.t, sim.y, sim.u, o);
  // Every number the reference gives for this controller is compared; a key the test does not
  // know is a failure, not a silent skip.
  const std::map<std::string, double> got{{"overshoot_deg", m.overshoot_deg},
                                          {"settling_1deg_s", m.settling_time_s},
                                          {"rise_10_90_s", m.rise_time_s},
                                          {"int_abs_u_3s", m.int_abs_u},
                                          {"final_value_deg", m.final_value_deg}};
  int compared = 0;
  for (const auto& [key, value] : expect.items()) {
    if (!value.is_number()) continue;  // "note"
    const auto it = got.find(key);
    if (it == got.end()) {
      ADD_FAILURE() << c.controller << ": reference key " << key << " has no metric to compare";
      continue;
    }
    ++compared;
    const double e = value.get<double>();
    if (e == 0.0) {
      EXPECT_NEAR(it->second, 0.0, 1e-6) << c.controller << " " << key;
    } else {
      EXPECT_NEAR(it->second / e, 1.0, tol)
          << c.controller << " " << key << ": got " << it->second << ", expected " << e;
    }
  }
  EXPECT_TRUE(expect.contains("overshoot_deg")) << c.controller;
  EXPECT_GE(compared, 2) << c.controller << ": too few reference numbers compared";
  std::cout << c.controller << ": OS " << m.overshoot_deg << " deg, Ts " << m.settling_time_s
            << " s, Tr " << m.rise_time_s << " s, int|u| " << m.int_abs_u << ", final "
            << m.final_value_deg << "\n";
}

TEST(StepMetrics, PaperPiEq26) {
  check_eq25({"PI_eq26", "PI_eq26"});
}
TEST(StepMetrics, PaperOccEq29) {
  check_eq25({"OCC_eq29", "OCC_eq29", true});
}
TEST(StepMetrics, PaperOccDualInputEq31) {
  check_eq25({"OCC_dual_input_eq31", "OCC_dual_input_eq31"});
}

}  // namespace
