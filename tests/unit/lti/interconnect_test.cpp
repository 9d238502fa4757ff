#include "vvt/lti/interconnect.hpp"

#include <gtest/gtest.h>

#include "lti_test_support.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/analysis.hpp"

namespace vvt::lti {
namespace {

using namespace vvt::lti::testing;

// Transfer function of `s`, compared against closed-form polynomials (made monic).
void expect_tf(const StateSpace& s, const Eigen::VectorXd& num, const Eigen::VectorXd& den,
               double tol) {
  const TransferFunction got = to_transfer_function(s);
  const TransferFunction want = monic(num, den);
  EXPECT_LT(rel_diff(got.den, want.den), tol);
  EXPECT_LT(rel_diff(got.num, want.num), tol);
}

const TransferFunction kG1{vec({1}), vec({1, 1}), 0.0};          // 1/(s+1)
const TransferFunction kG2{vec({1, 2}), vec({1, 3}), 0.0};       // (s+2)/(s+3), biproper
const TransferFunction kG3{vec({2, 1}), vec({1, 0.5, 4}), 0.0};  // (2s+1)/(s^2+0.5s+4)

TEST(Interconnect, SeriesIsProduct) {
  expect_tf(series(to_state_space(kG1), to_state_space(kG2)), polymul(kG1.num, kG2.num),
            polymul(kG1.den, kG2.den), 1e-14);
  expect_tf(series(to_state_space(kG2), to_state_space(kG3)), polymul(kG2.num, kG3.num),
            polymul(kG2.den, kG3.den), 1e-14);
}

TEST(Interconnect, ParallelIsSum) {
  const Eigen::VectorXd num = polyadd(polymul(kG2.num, kG3.den), polymul(kG3.num, kG2.den));
  expect_tf(parallel(to_state_space(kG2), to_state_space(kG3)), num, polymul(kG2.den, kG3.den),
            1e-14);
}

TEST(Interconnect, FeedbackClosedForms) {
  // u = r + sign k y:  y/r = ng dk / (dg dk - sign ng nk).
  const StateSpace g = to_state_space(kG3);
  const StateSpace k = to_state_space(kG2);
  const Eigen::VectorXd num = polymul(kG3.num, kG2.den);
  const Eigen::VectorXd dd = polymul(kG3.den, kG2.den);
  const Eigen::VectorXd nn = polymul(kG3.num, kG2.num);
  expect_tf(feedback(g, k), num, polyadd(dd, nn), 1e-13);
  expect_tf(feedback(g, k, -1), num, polyadd(dd, nn), 1e-13);
  expect_tf(feedback(g, k, +1), num, polyadd(dd, -nn), 1e-13);
}

TEST(Interconnect, FeedbackWithFeedthroughInBothPaths) {
  // g = (s+2)/(s+3) and k = 0.5 (s+4)/(s+1): Dg Dk = 0.5, loop still well posed.
  const TransferFunction kt{vec({0.5, 2}), vec({1, 1}), 0.0};
  const Eigen::VectorXd num = polymul(kG2.num, kt.den);
  const Eigen::VectorXd dd = polymul(kG2.den, kt.den);
  const Eigen::VectorXd nn = polymul(kG2.num, kt.num);
  expect_tf(feedback(to_state_space(kG2), to_state_space(kt), -1), num, polyadd(dd, nn), 1e-13);
  expect_tf(feedback(to_state_space(kG2), to_state_space(kt), +1), num, polyadd(dd, -nn), 1e-13);
}

TEST(Interconnect, UnityFeedbackLoopOfPaperPi) {
  // K G / (1 + K G) with the paper's PI (Eq. 26) and plant (Eq. 25).
  const auto pi = vvt::testing::paper_controller("PI_eq26");
  const TransferFunction g = paper_tf("G_nominal_eq25");
  const StateSpace loop =
      unity_feedback_loop(to_state_space({pi.num, pi.den, 0.0}), to_state_space(g));
  const Eigen::VectorXd nn = polymul(pi.num, g.num);
  expect_tf(loop, nn, polyadd(polymul(pi.den, g.den), nn), 1e-12);
  EXPECT_TRUE(is_stable(loop));
  EXPECT_NEAR(dc_gain(loop)(0, 0), 1.0, 1e-12);  // integral action
}

TEST(Interconnect, MimoFeedbackMatchesFrequencyDomain) {
  // y = (I - sign G K)^-1 G r at a test frequency, 2 inputs and 2 outputs.
  const StateSpace g{mat({{-1, 0.5}, {0, -2}}), mat({{1, 0}, {0.3, 1}}), mat({{1, 0}, {0.2, 1}}),
                     mat({{0.1, 0}, {0, 0}}), 0.0};
  const StateSpace k{mat({{-4}}), mat({{1, 0.5}}), mat({{2}, {-1}}), mat({{0.3, 0}, {0, 0.2}}),
                     0.0};
  for (int sign : {-1, 1}) {
    const StateSpace cl = feedback(g, k, sign);
    for (double w : {0.0, 0.7, 3.0}) {
      const Eigen::MatrixXcd gw = frequency_response(g, w);
      const Eigen::MatrixXcd kw = frequency_response(k, w);
      const Eigen::MatrixXcd want =
          (Eigen::MatrixXcd::Identity(2, 2) - static_cast<double>(sign) * gw * kw).inverse() * gw;
      EXPECT_LT((frequency_response(cl, w) - want).norm() / want.norm(), 1e-13) << sign << " " << w;
    }
  }
}

TEST(Interconnect, IllPosedLoopIsAnError) {
  const StateSpace one = static_gain(mat({{1.0}}));
  expect_throw_with<NumericalError>([&] { feedback(one, one, +1); }, "not well posed");
  EXPECT_NO_THROW(feedback(one, one, -1));
  expect_throw_with<InvalidArgument>([&] { feedback(one, one, 2); }, "sign");
}

TEST(Interconnect, OperandsMustAgree) {
  const StateSpace c = to_state_space(kG1);
  StateSpace d = c;
  d.ts = 0.01;
  expect_throw_with<InvalidArgument>([&] { series(c, d); }, "domain");
  expect_throw_with<InvalidArgument>([&] { parallel(c, d); }, "domain");
  StateSpace d2 = d;
  d2.ts = 0.02;
  expect_throw_with<InvalidArgument>([&] { feedback(d, d2); }, "period");
  const StateSpace two_out = static_gain(mat({{1.0}, {2.0}}));
  expect_throw_with<InvalidArgument>([&] { series(two_out, c); }, "inputs");
  expect_throw_with<InvalidArgument>([&] { parallel(two_out, c); }, "sizes");
  expect_throw_with<InvalidArgument>([&] { feedback(two_out, c); }, "controller");
  EXPECT_EQ(series(d, d).ts, 0.01);
}

}  // namespace
}  // namespace vvt::lti
