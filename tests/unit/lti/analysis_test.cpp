#include "vvt/lti/analysis.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "lti_test_support.hpp"
#include "vvt/error.hpp"

namespace vvt::lti {
namespace {

using namespace vvt::lti::testing;

TEST(Analysis, PolesAreEigenvalues) {
  // (s + 1)(s + 2)(s^2 + 2 s + 5): poles -1, -2, -1 +- 2j.
  const Eigen::VectorXd den = polymul(polymul(vec({1, 1}), vec({1, 2})), vec({1, 2, 5}));
  const StateSpace s = to_state_space({vec({1}), den, 0.0});
  expect_same_set(poles(s), {cd(-1, 0), cd(-2, 0), cd(-1, 2), cd(-1, -2)}, 1e-13);
}

TEST(Analysis, PolesOfPaperResonantModel) {
  // Eigenvalues of the companion matrix of G1500_4 satisfy den(p) = 0 to rounding.
  const TransferFunction tf = paper_tf("G1500_4");
  const Eigen::VectorXcd p = poles(to_state_space(tf));
  ASSERT_EQ(p.size(), 4);
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    // |den(p)| relative to the size of its terms.
    double scale = 0.0;
    for (Eigen::Index k = 0; k < tf.den.size(); ++k) {
      scale += std::abs(tf.den(k)) *
               std::pow(std::abs(p(i)), static_cast<double>(tf.den.size() - 1 - k));
    }
    EXPECT_LT(std::abs(polyval(tf.den, p(i))) / scale, 1e-14) << p(i);
  }
}

TEST(Analysis, ZerosSisoBiproperMatchQuadraticFormula) {
  // G_nominal_eq25: 0.0003 s^2 - 0.06 s + 647.2 = 0.
  const auto tf = paper_tf("G_nominal_eq25");
  const double a = tf.num(0), b = tf.num(1), c = tf.num(2);
  const cd root = std::sqrt(cd(b * b - 4 * a * c));
  expect_same_set(zeros(to_state_space(tf)), {(-b + root) / (2 * a), (-b - root) / (2 * a)}, 1e-13);
}

TEST(Analysis, ZerosSisoStrictlyProperRelativeDegreeTwo) {
  // 3 (s - 2)(s + 5) / ((s + 1)(s^2 + 0.4 s + 9)(s + 40)), in a rotated (non-canonical) basis too.
  const Eigen::VectorXd num = 3.0 * polymul(vec({1, -2}), vec({1, 5}));
  const Eigen::VectorXd den = polymul(polymul(vec({1, 1}), vec({1, 0.4, 9})), vec({1, 40}));
  const StateSpace s = to_state_space({num, den, 0.0});
  expect_same_set(zeros(s), {cd(2, 0), cd(-5, 0)}, 1e-12);
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(
                                mat({{2, 1, 0, 3}, {1, -3, 2, 0}, {0, 2, 4, -1}, {1, 0, -1, 2}}))
                                .householderQ();
  const StateSpace r{q.transpose() * s.a * q, q.transpose() * s.b, s.c * q, s.d, 0.0};
  expect_same_set(zeros(r), {cd(2, 0), cd(-5, 0)}, 1e-12);
  // No finite zeros: 1 / den.
  EXPECT_EQ(zeros(to_state_space({vec({1}), den, 0.0})).size(), 0);
}

TEST(Analysis, ZerosMimoFromRosenbrockPencil) {
  // diag(g1, g2): g1 = (s + 3)/((s + 1)(s + 2)), g2 = 2 (s - 4)/(s + 5) (biproper). Zeros -3 and 4.
  const StateSpace g1 = to_state_space({vec({1, 3}), polymul(vec({1, 1}), vec({1, 2})), 0.0});
  const StateSpace g2 = to_state_space({vec({2, -8}), vec({1, 5}), 0.0});
  StateSpace s;
  s.a = Eigen::MatrixXd::Zero(3, 3);
  s.a.topLeftCorner(2, 2) = g1.a;
  s.a(2, 2) = g2.a(0, 0);
  s.b = Eigen::MatrixXd::Zero(3, 2);
  s.b.block(0, 0, 2, 1) = g1.b;
  s.b(2, 1) = g2.b(0, 0);
  s.c = Eigen::MatrixXd::Zero(2, 3);
  s.c.block(0, 0, 1, 2) = g1.c;
  s.c(1, 2) = g2.c(0, 0);
  s.d = mat({{0, 0}, {0, 2}});
  expect_same_set(zeros(s), {cd(-3, 0), cd(4, 0)}, 1e-12);
  s.c = s.c.topRows(1).eval();
  s.d = s.d.topRows(1).eval();
  expect_throw_with<InvalidArgument>([&] { zeros(s); }, "square");
}

TEST(Analysis, DcGainContinuousAndDiscrete) {
  const auto& ref = vvt::testing::paper_numbers().at("models").at("G_nominal_eq25");
  const StateSpace g = paper_ss("G_nominal_eq25");
  EXPECT_NEAR(dc_gain(g)(0, 0), 647.2 / 20.67, 1e-12 * 31.3);
  EXPECT_NEAR(dc_gain(g)(0, 0), ref.at("dc_gain").get<double>(), 1e-4);
  // Discrete: 0.5 / (z - 0.8) + 0.1 at z = 1 is 2.6.
  const StateSpace d{mat({{0.8}}), mat({{1.0}}), mat({{0.5}}), mat({{0.1}}), 0.01};
  EXPECT_NEAR(dc_gain(d)(0, 0), 2.6, 1e-14);
  EXPECT_EQ(dc_gain(static_gain(mat({{3, 4}}))), mat({{3, 4}}));
}

TEST(Analysis, DcGainOfIntegratorIsAnError) {
  // PI controller (0.2 s + 0.1)/s has a pole at s = 0.
  const auto pi = vvt::testing::paper_controller("PI_eq26");
  expect_throw_with<NumericalError>(
      [&] {
        dc_gain(to_state_space({pi.num, pi.den, 0.0}));
      },
      "integrator");
  const StateSpace sum{mat({{1.0}}), mat({{1.0}}), mat({{1.0}}), mat({{0.0}}), 0.005};
  expect_throw_with<NumericalError>([&] { dc_gain(sum); }, "z = 1");
}

TEST(Analysis, FrequencyResponseMatchesPolynomialEvaluation) {
  for (const char* name : {"G_nominal_eq25", "G1000_4", "G1500_4"}) {
    const TransferFunction tf = paper_tf(name);
    const StateSpace s = to_state_space(tf);
    for (double w : log_frequencies_rad(0.01, 100.0, 57)) {
      const cd jw(0.0, w);
      const cd want = polyval(tf.num, jw) / polyval(tf.den, jw);
      const cd got = frequency_response_siso(s, w);
      EXPECT_LT(std::abs(got - want) / std::abs(want), 1e-12) << name << " at " << w << " rad/s";
    }
  }
}

TEST(Analysis, DiscreteFrequencyResponseUsesUnitCircle) {
  // (z + 0.5) / (z^2 - 1.2 z + 0.5), T = 0.01 s.
  const TransferFunction tf{vec({1, 0.5}), vec({1, -1.2, 0.5}), 0.01};
  const StateSpace s = to_state_space(tf);
  for (double w : {0.0, 1.0, 50.0, 314.0}) {
    const cd z = std::polar(1.0, w * 0.01);
    const cd want = polyval(tf.num, z) / polyval(tf.den, z);
    EXPECT_LT(std::abs(frequency_response_siso(s, w) - want) / std::abs(want), 1e-13);
  }
}

TEST(Analysis, MimoFrequencyResponseIsMatrix) {
  const StateSpace s{mat({{-1, 0}, {0, -2}}), mat({{1, 0}, {0, 1}}), mat({{1, 1}, {0, 1}}),
                     mat({{0, 0}, {0, 0}}), 0.0};
  const Eigen::MatrixXcd g = frequency_response(s, 2.0);
  const cd jw(0, 2);
  EXPECT_LT(std::abs(g(0, 0) - 1.0 / (jw + 1.0)), 1e-15);
  EXPECT_LT(std::abs(g(0, 1) - 1.0 / (jw + 2.0)), 1e-15);
  EXPECT_LT(std::abs(g(1, 0)), 1e-15);
  EXPECT_LT(std::abs(g(1, 1) - 1.0 / (jw + 2.0)), 1e-15);
  expect_throw_with<InvalidArgument>([&] { frequency_response_siso(s, 1.0); }, "SISO");
}

TEST(Analysis, FrequencyResponseAtAPoleIsAnError) {
  const StateSpace osc = to_state_space({vec({1}), vec({1, 0, 4}), 0.0});  // poles +-2j
  expect_throw_with<NumericalError>([&] { frequency_response(osc, 2.0); }, "pole");
  EXPECT_NO_THROW(frequency_response(osc, 1.9));
}

TEST(Analysis, Stability) {
  const StateSpace stable = paper_ss("G1500_4");
  EXPECT_TRUE(is_stable(stable));
  EXPECT_LT(spectral_bound(stable), 0.0);
  const StateSpace unstable = to_state_space({vec({1}), vec({1, -0.5}), 0.0});
  EXPECT_FALSE(is_stable(unstable));
  EXPECT_NEAR(spectral_bound(unstable), 0.5, 1e-15);
  const StateSpace d{mat({{0.5, 0.0}, {0.0, -0.99}}), mat({{1}, {1}}), mat({{1, 1}}), mat({{0}}),
                     0.1};
  EXPECT_TRUE(is_stable(d));
  EXPECT_NEAR(spectral_bound(d), 0.99, 1e-15);
  const StateSpace d_unstable{mat({{1.01}}), mat({{1}}), mat({{1}}), mat({{0}}), 0.1};
  EXPECT_FALSE(is_stable(d_unstable));
  EXPECT_TRUE(is_stable(static_gain(mat({{2}}))));
}

TEST(Analysis, LogFrequencies) {
  const auto w = log_frequencies_rad(0.1, 10.0, 5);
  ASSERT_EQ(w.size(), 5u);
  EXPECT_DOUBLE_EQ(w.front(), 2 * std::numbers::pi * 0.1);
  EXPECT_DOUBLE_EQ(w.back(), 2 * std::numbers::pi * 10.0);
  for (size_t i = 1; i < w.size(); ++i) EXPECT_NEAR(w[i] / w[i - 1], std::sqrt(10.0), 1e-13);
  EXPECT_EQ(log_frequencies_rad(2.0, 2.0, 1).size(), 1u);
  EXPECT_THROW(log_frequencies_rad(0.0, 1.0, 10), InvalidArgument);
  EXPECT_THROW(log_frequencies_rad(2.0, 1.0, 10), InvalidArgument);
  EXPECT_THROW(log_frequencies_rad(1.0, 2.0, 1), InvalidArgument);
  EXPECT_THROW(log_frequencies_rad(1.0, 2.0, 0), InvalidArgument);
}

}  // namespace
}  // namespace vvt::lti
