#include "vvt/lti/transfer_function.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "lti_test_support.hpp"
#include "vvt/error.hpp"

namespace vvt::lti {
namespace {

using namespace vvt::lti::testing;

const char* const kPaperModels[] = {"G_nominal_eq25", "G1000_4", "G1000_2", "G1500_4", "G1500_2"};

TEST(TransferFunction, NormalizedStripsZerosAndMakesMonic) {
  const auto tf = normalized({vec({0.0, 0.0, 4.0, 2.0}), vec({0.0, 2.0, 6.0, 4.0}), 0.01});
  EXPECT_EQ(tf.num, vec({2.0, 1.0}));
  EXPECT_EQ(tf.den, vec({1.0, 3.0, 2.0}));
  EXPECT_EQ(tf.ts, 0.01);
  EXPECT_EQ(normalized({vec({0.0}), vec({1.0, 1.0}), 0.0}).num, vec({0.0}));
}

TEST(TransferFunction, NormalizedRejectsBadInput) {
  expect_throw_with<InvalidArgument>(
      [] {
        normalized({vec({1, 0, 0}), vec({1, 1}), 0.0});
      },
      "improper");
  expect_throw_with<InvalidArgument>(
      [] {
        normalized({vec({1}), vec({0, 0}), 0.0});
      },
      "denominator is zero");
  expect_throw_with<InvalidArgument>(
      [] {
        normalized({Eigen::VectorXd(0), vec({1}), 0.0});
      },
      "numerator is empty");
  expect_throw_with<InvalidArgument>(
      [] {
        normalized({vec({std::numeric_limits<double>::quiet_NaN()}), vec({1}), 0.0});
      },
      "non-finite");
  expect_throw_with<InvalidArgument>(
      [] {
        normalized({vec({1}), vec({1, 1}), -1.0});
      },
      "sample period");
}

TEST(TransferFunction, ControllableCanonicalForm) {
  // The layout of the paper's Eq. 27 (which is a rounded, strictly proper variant of Eq. 25).
  const StateSpace s = paper_ss("G_nominal_eq25");
  EXPECT_DOUBLE_EQ(s.a(0, 0), -7.615);
  EXPECT_DOUBLE_EQ(s.a(0, 1), -20.67);
  EXPECT_EQ(s.a.row(1), mat({{1.0, 0.0}}));
  EXPECT_EQ(s.b, mat({{1.0}, {0.0}}));
  EXPECT_DOUBLE_EQ(s.c(0, 0), -0.06 - 0.0003 * 7.615);
  EXPECT_DOUBLE_EQ(s.c(0, 1), 647.2 - 0.0003 * 20.67);
  EXPECT_DOUBLE_EQ(s.d(0, 0), 0.0003);
}

TEST(TransferFunction, RoundTripOfPaperModels) {
  for (const char* name : kPaperModels) {
    const TransferFunction tf = paper_tf(name);
    const TransferFunction want = monic(tf.num, tf.den);
    const TransferFunction got = to_transfer_function(to_state_space(tf));
    EXPECT_LT(rel_diff(got.den, want.den), 1e-12) << name;
    EXPECT_LT(rel_diff(got.num, want.num), 1e-12) << name;
    EXPECT_LT(max_coef_rel_diff(got.den, want.den), 1e-12) << name;
    EXPECT_LT(max_coef_rel_diff(got.num, want.num), 1e-11) << name;
    EXPECT_EQ(got.ts, 0.0);
  }
}

TEST(TransferFunction, RoundTripOfStrictlyProperAndDiscrete) {
  // 3 (s - 2)(s + 5) / ((s + 1)(s^2 + 0.4 s + 9)(s + 40)), relative degree 2, as a discrete tf too.
  const Eigen::VectorXd num = 3.0 * polymul(vec({1, -2}), vec({1, 5}));
  const Eigen::VectorXd den = polymul(polymul(vec({1, 1}), vec({1, 0.4, 9})), vec({1, 40}));
  for (double ts : {0.0, 0.005}) {
    const TransferFunction got = to_transfer_function(to_state_space({num, den, ts}));
    EXPECT_LT(max_coef_rel_diff(got.den, den), 1e-13);
    EXPECT_LT(rel_diff(got.num, num), 1e-13);
    EXPECT_EQ(got.ts, ts);
  }
}

// A fixed orthogonal matrix from the QR of a well-conditioned matrix.
Eigen::MatrixXd fixed_orthogonal() {
  const Eigen::MatrixXd m = mat({{2, 1, 0, 3}, {1, -3, 2, 0}, {0, 2, 4, -1}, {1, 0, -1, 2}});
  return Eigen::HouseholderQR<Eigen::MatrixXd>(m).householderQ();
}

StateSpace transformed(const StateSpace& s, const Eigen::MatrixXd& q) {
  return StateSpace{q.transpose() * s.a * q, q.transpose() * s.b, s.c * q, s.d, s.ts};
}

TEST(TransferFunction, InvariantUnderOrthogonalStateTransformation) {
  // A non-canonical realisation: the coefficients must not depend on the state coordinates.
  const Eigen::VectorXd num = 3.0 * polymul(vec({1, -2}), vec({1, 5}));
  const Eigen::VectorXd den = polymul(polymul(vec({1, 1}), vec({1, 0.4, 9})), vec({1, 40}));
  const TransferFunction got =
      to_transfer_function(transformed(to_state_space({num, den, 0.0}), fixed_orthogonal()));
  EXPECT_LT(max_coef_rel_diff(got.den, den), 1e-12);
  EXPECT_LT(rel_diff(got.num, num), 1e-12);
}

TEST(TransferFunction, BadlyScaledNonCanonicalRealisation) {
  // G1500_4 has ||A|| ~ 2.4e5 in canonical form. Rotating the state mixes the entries, so merely
  // forming Q'AQ perturbs the slow poles by ~eps ||A||: the characteristic polynomial itself is
  // then only determined to ~1e-11. The numerator must be as accurate as the denominator (the
  // rank-one identity det(sI - A + BC) - det(sI - A) loses a further factor ~50 here).
  const TransferFunction tf = paper_tf("G1500_4");
  const TransferFunction want = monic(tf.num, tf.den);
  const TransferFunction got =
      to_transfer_function(transformed(to_state_space(tf), fixed_orthogonal()));
  const double den_err = rel_diff(got.den, want.den);
  EXPECT_LT(den_err, 1e-10);
  EXPECT_LT(rel_diff(got.num, want.num), 2.0 * den_err + 1e-14);
}

TEST(TransferFunction, StaticGainAndFirstOrder) {
  const StateSpace k = to_state_space({vec({6.0}), vec({2.0}), 0.0});
  EXPECT_EQ(k.order(), 0);
  EXPECT_EQ(k.d(0, 0), 3.0);
  const TransferFunction back = to_transfer_function(k);
  EXPECT_EQ(back.num, vec({3.0}));
  EXPECT_EQ(back.den, vec({1.0}));

  // 2/(s + 3): A = -3, B = 1, C = 2.
  const StateSpace g = to_state_space({vec({2.0}), vec({1.0, 3.0}), 0.0});
  EXPECT_EQ(g.a, mat({{-3.0}}));
  EXPECT_EQ(g.c, mat({{2.0}}));
  const TransferFunction tf = to_transfer_function(g);
  EXPECT_EQ(tf.num, vec({2.0}));  // the exactly-zero leading coefficient (D = 0) is dropped
  EXPECT_EQ(tf.den, vec({1.0, 3.0}));
}

TEST(TransferFunction, ToTransferFunctionNeedsSiso) {
  StateSpace s{mat({{-1}}), mat({{1, 1}}), mat({{1}}), mat({{0, 0}}), 0.0};
  expect_throw_with<InvalidArgument>([&] { to_transfer_function(s); }, "SISO");
  s.a(0, 0) = std::numeric_limits<double>::infinity();
  expect_throw_with<InvalidArgument>([&] { to_transfer_function(s); }, "non-finite");
}

}  // namespace
}  // namespace vvt::lti
