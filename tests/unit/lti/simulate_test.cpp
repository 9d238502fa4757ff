#include "vvt/lti/simulate.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "lti_test_support.hpp"
#include "random_systems.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::lti {
namespace {

using namespace vvt::lti::testing;

TEST(Simulate, FirstOrderStepMatchesClosedForm) {
  // x+ = a x + b u, y = c x + d u, unit step: y(k) = d + c b (1 - a^k) / (1 - a).
  const double a = 0.9, b = 0.5, c = 2.0, d = 0.1;
  const StateSpace s{mat({{a}}), mat({{b}}), mat({{c}}), mat({{d}}), 0.01};
  const Eigen::MatrixXd y = simulate(s, Eigen::MatrixXd::Ones(50, 1));
  for (int k = 0; k < 50; ++k)
    EXPECT_NEAR(y(k, 0), d + c * b * (1 - std::pow(a, k)) / (1 - a), 1e-13) << k;
}

TEST(Simulate, SingleInputFastPathMatchesTheGeneralOne) {
  // Orders 1..9 take the fixed-size single-input path; the same plant with a second (zero-gain)
  // input takes the general one. Both must give the same response to rounding.
  for (int n = 1; n <= 11; ++n) {
    const StateSpace g =
        c2d(vvt::test::random_stable_plant(n, static_cast<unsigned>(n)), 0.01, Discretization::zoh);
    StateSpace two = g;
    two.b.conservativeResize(n, 2);
    two.b.col(1).setZero();
    two.d = Eigen::MatrixXd::Constant(1, 2, 0.0);
    two.d(0, 0) = 0.25;
    StateSpace one = g;
    one.d(0, 0) = 0.25;
    const Eigen::MatrixXd u = vvt::test::random_matrix(400, 2, 100 + static_cast<unsigned>(n));
    const Eigen::VectorXd x0 = vvt::test::random_matrix(n, 1, 200 + static_cast<unsigned>(n));
    const Eigen::MatrixXd fast = simulate(one, u.col(0), x0);
    const Eigen::MatrixXd general = simulate(two, u, x0);
    EXPECT_LE((fast - general).cwiseAbs().maxCoeff(), 1e-12 * general.cwiseAbs().maxCoeff())
        << "order " << n;
  }
}

TEST(Simulate, InitialStateResponse) {
  const StateSpace s{mat({{0.5, 1.0}, {0.0, -0.5}}), mat({{0}, {1}}), mat({{1, 0}}), mat({{0}}),
                     0.1};
  const Eigen::Vector2d x0(1.0, 2.0);
  const Eigen::MatrixXd y = simulate(s, Eigen::MatrixXd::Zero(10, 1), x0);
  Eigen::MatrixXd ak = Eigen::MatrixXd::Identity(2, 2);
  for (int k = 0; k < 10; ++k) {
    EXPECT_NEAR(y(k, 0), (s.c * ak * x0)(0), 1e-15);
    ak = s.a * ak;
  }
}

TEST(Simulate, MarkovParametersAreImpulseResponse) {
  const StateSpace s{mat({{0.5, 0.2}, {-0.1, 0.7}}), mat({{1, 0}, {0.5, 1}}), mat({{1, -1}}),
                     mat({{0.3, 0}}), 0.005};
  const auto h = markov_parameters(s, 8);
  ASSERT_EQ(h.size(), 8u);
  EXPECT_EQ(h[0], s.d);
  EXPECT_EQ(h[1], s.c * s.b);
  EXPECT_LT((h[3] - s.c * s.a * s.a * s.b).norm(), 1e-16);
  for (int input = 0; input < 2; ++input) {
    Eigen::MatrixXd u = Eigen::MatrixXd::Zero(8, 2);
    u(0, input) = 1.0;
    const Eigen::MatrixXd y = simulate(s, u);
    for (int k = 0; k < 8; ++k) EXPECT_NEAR(y(k, 0), h[static_cast<size_t>(k)](0, input), 1e-15);
  }
  EXPECT_TRUE(markov_parameters(s, 0).empty());
  StateSpace cont = s;
  cont.ts = 0.0;
  EXPECT_THROW(markov_parameters(cont, 3), InvalidArgument);
}

TEST(Simulate, ContinuousStepResponseIsExactAtSamples) {
  // 3 / (0.2 s + 1): y(t) = 3 (1 - exp(-t / 0.2)).
  const StateSpace g = to_state_space({vec({3}), vec({0.2, 1}), 0.0});
  const Eigen::MatrixXd y = step_response(g, 0.01, 200);
  ASSERT_EQ(y.rows(), 200);
  for (int k = 0; k < 200; ++k)
    EXPECT_NEAR(y(k, 0), 3.0 * (1.0 - std::exp(-0.01 * k / 0.2)), 1e-13) << k;
}

TEST(Simulate, SecondOrderStepResponse) {
  // w^2 / (s^2 + 2 z w s + w^2): y = 1 - exp(-z w t) (cos(wd t) + z / sqrt(1 - z^2) sin(wd t)).
  const double w = 10.0, z = 0.3, wd = w * std::sqrt(1 - z * z);
  const StateSpace g = to_state_space({vec({w * w}), vec({1, 2 * z * w, w * w}), 0.0});
  const Eigen::MatrixXd y = step_response(g, 0.005, 400);
  for (int k = 0; k < 400; ++k) {
    const double t = 0.005 * k;
    const double want =
        1 - std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t));
    EXPECT_NEAR(y(k, 0), want, 1e-12) << t;
  }
}

TEST(Simulate, DiscreteStepResponseAtMultiplesOfThePeriod) {
  const StateSpace s{mat({{0.9}}), mat({{0.5}}), mat({{2.0}}), mat({{0.1}}), 0.01};
  const Eigen::MatrixXd full = step_response(s, 0.01, 40);
  const Eigen::MatrixXd strided = step_response(s, 0.04, 10);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(strided(k, 0), full(4 * k, 0));
  EXPECT_THROW(step_response(s, 0.015, 10), InvalidArgument);
  EXPECT_THROW(step_response(s, 0.005, 10), InvalidArgument);
}

TEST(Simulate, StepResponseSelectsInput) {
  const StateSpace s{mat({{0.5}}), mat({{1, 2}}), mat({{1}, {3}}), mat({{0, 0}, {0, 1}}), 0.1};
  const Eigen::MatrixXd y = step_response(s, 0.1, 3, 1);
  ASSERT_EQ(y.cols(), 2);
  EXPECT_DOUBLE_EQ(y(0, 1), 1.0);            // D(1,1)
  EXPECT_DOUBLE_EQ(y(1, 0), 2.0);            // C B(:,1)
  EXPECT_DOUBLE_EQ(y(2, 1), 3 * 3.0 + 1.0);  // 3 (2 + 0.5*2) + 1
  EXPECT_THROW(step_response(s, 0.1, 3, 2), InvalidArgument);
  EXPECT_THROW(step_response(s, 0.1, 0), InvalidArgument);
  EXPECT_THROW(step_response(s, -0.1, 3), InvalidArgument);
}

TEST(Simulate, BadInputsAreErrors) {
  const StateSpace s{mat({{0.5}}), mat({{1}}), mat({{1}}), mat({{0}}), 0.1};
  StateSpace cont = s;
  cont.ts = 0.0;
  expect_throw_with<InvalidArgument>([&] { simulate(cont, Eigen::MatrixXd::Ones(3, 1)); },
                                     "continuous");
  expect_throw_with<InvalidArgument>([&] { simulate(s, Eigen::MatrixXd::Ones(3, 2)); }, "columns");
  expect_throw_with<InvalidArgument>(
      [&] { simulate(s, Eigen::MatrixXd::Ones(3, 1), Eigen::Vector2d(1, 1)); }, "initial state");
  Eigen::MatrixXd u = Eigen::MatrixXd::Ones(3, 1);
  u(1, 0) = std::nan("");
  expect_throw_with<InvalidArgument>([&] { simulate(s, u); }, "non-finite");
  const StateSpace unstable{mat({{10.0}}), mat({{1}}), mat({{1}}), mat({{0}}), 0.1};
  expect_throw_with<NumericalError>([&] { simulate(unstable, Eigen::MatrixXd::Ones(400, 1)); },
                                    "overflow");
}

}  // namespace
}  // namespace vvt::lti
