#include "vvt/lti/bode.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "lti_test_support.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/analysis.hpp"

namespace vvt::lti {
namespace {

using namespace vvt::lti::testing;

TEST(Bode, FirstOrderLagMatchesItsClosedForm) {
  // 1/(s + 1): |G| = 1/sqrt(1 + w^2), phase -atan(w).
  const StateSpace s = to_state_space({vec({1}), vec({1, 1}), 0.0});
  const std::vector<double> w = {0.01, 0.5, 1.0, 3.0, 100.0};
  const Bode b = bode_siso(s, w);
  for (std::size_t i = 0; i < w.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    EXPECT_NEAR(b.magnitude_db[k], -10.0 * std::log10(1.0 + w[i] * w[i]), 1e-12);
    EXPECT_NEAR(b.phase_deg[k], -std::atan(w[i]) * 180.0 / std::numbers::pi, 1e-10);
  }
}

TEST(Bode, PhaseOfAThirdOrderLagIsUnwrappedPastMinus180) {
  // 1/(s + 1)^3: phase -3 atan(w), which passes -180 at w = sqrt(3) and tends to -270.
  const Eigen::VectorXd den = polymul(polymul(vec({1, 1}), vec({1, 1})), vec({1, 1}));
  const StateSpace s = to_state_space({vec({1}), den, 0.0});
  const std::vector<double> w = log_frequencies_rad(0.01, 50.0, 400);
  const Bode b = bode_siso(s, w);
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_NEAR(b.phase_deg[static_cast<Eigen::Index>(i)],
                -3.0 * std::atan(w[i]) * 180.0 / std::numbers::pi, 1e-8);
  }
  EXPECT_LT(b.phase_deg[b.phase_deg.size() - 1], -260.0);
}

TEST(Bode, RefusesAMimoSystem) {
  StateSpace s;
  s.a = Eigen::MatrixXd::Identity(1, 1) * -1.0;
  s.b = Eigen::MatrixXd::Ones(1, 2);
  s.c = Eigen::MatrixXd::Ones(1, 1);
  s.d = Eigen::MatrixXd::Zero(1, 2);
  EXPECT_THROW(bode_siso(s, {1.0}), InvalidArgument);
}

}  // namespace
}  // namespace vvt::lti
