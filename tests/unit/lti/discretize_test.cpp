#include "vvt/lti/discretize.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "lti_test_support.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/analysis.hpp"

namespace vvt::lti {
namespace {

using namespace vvt::lti::testing;

double rel(const Eigen::MatrixXd& got, const Eigen::MatrixXd& want) {
  return (got - want).norm() / std::max(want.norm(), 1e-300);
}

// A stable 3-state, 2-input, 2-output continuous system with a complex pair.
StateSpace mimo_continuous() {
  return StateSpace{mat({{-1.0, 4.0, 0.0}, {-4.0, -1.0, 0.5}, {0.0, 0.0, -3.0}}),
                    mat({{1.0, 0.0}, {0.0, 0.5}, {1.0, 1.0}}),
                    mat({{1.0, 0.0, 2.0}, {0.0, 1.0, -1.0}}), mat({{0.0, 0.1}, {0.2, 0.0}}), 0.0};
}

TEST(Discretize, ZohFirstOrderClosedForm) {
  // a, b -> exp(aT), (exp(aT) - 1) / a * b.
  const double a = -3.0, b = 2.0, c = 1.5, t = 0.005;
  const StateSpace d = c2d(StateSpace{mat({{a}}), mat({{b}}), mat({{c}}), mat({{0.4}}), 0.0}, t);
  EXPECT_NEAR(d.a(0, 0), std::exp(a * t), 1e-16);
  EXPECT_NEAR(d.b(0, 0), std::expm1(a * t) / a * b, 1e-17);
  EXPECT_EQ(d.c(0, 0), c);
  EXPECT_EQ(d.d(0, 0), 0.4);
  EXPECT_EQ(d.ts, t);
}

TEST(Discretize, ZohDoubleIntegratorClosedForm) {
  const double t = 0.1;
  const StateSpace d =
      c2d(StateSpace{mat({{0, 1}, {0, 0}}), mat({{0}, {1}}), mat({{1, 0}}), mat({{0}}), 0.0}, t);
  EXPECT_LT(rel(d.a, mat({{1, t}, {0, 1}})), 1e-15);
  EXPECT_LT(rel(d.b, mat({{t * t / 2}, {t}})), 1e-15);
}

TEST(Discretize, TustinFirstOrderClosedForm) {
  // 1/(s + a) -> (z + 1) / ((alpha + a) z + (a - alpha)), alpha = 2/T.
  const double a = 4.0, t = 0.01, alpha = 2.0 / t;
  const StateSpace d = c2d(to_state_space({vec({1}), vec({1, a}), 0.0}), t, Discretization::tustin);
  const TransferFunction tf = to_transfer_function(d);
  const TransferFunction want = monic(vec({1, 1}), vec({alpha + a, a - alpha}));
  EXPECT_LT(max_coef_rel_diff(tf.num, want.num), 1e-14);
  EXPECT_LT(max_coef_rel_diff(tf.den, want.den), 1e-14);
  EXPECT_EQ(tf.ts, t);
}

TEST(Discretize, TustinPrewarpMatchesResponseAtW0) {
  const StateSpace g = paper_ss("G1500_4");
  const double w0 = 2 * std::numbers::pi * 12.255, t = 0.005;
  const StateSpace d = c2d(g, t, Discretization::tustin, w0);
  const cd want = frequency_response_siso(g, w0);
  EXPECT_LT(std::abs(frequency_response_siso(d, w0) - want) / std::abs(want), 1e-12);
  // Without prewarping the resonance is shifted, so the response there differs clearly.
  const StateSpace plain = c2d(g, t, Discretization::tustin);
  EXPECT_GT(std::abs(frequency_response_siso(plain, w0) - want) / std::abs(want), 1e-2);
}

TEST(Discretize, TustinMatchesAlgorithmsNoteTransferFunction) {
  // algorithms.md §4.2 writes d2c with Bc = 2 alpha E^-2 Bd, Cc = Cd; ours differs only in state
  // scaling, so the transfer functions agree.
  const StateSpace d = c2d(paper_ss("G1000_4"), 0.005, Discretization::tustin);
  const StateSpace c = d2c(d, Discretization::tustin);
  const double alpha = 2.0 / 0.005;
  const Eigen::MatrixXd e_inv = (Eigen::MatrixXd::Identity(4, 4) + d.a).inverse();
  const StateSpace note{alpha * e_inv * (d.a - Eigen::MatrixXd::Identity(4, 4)),
                        2 * alpha * e_inv * e_inv * d.b, d.c, d.d - d.c * e_inv * d.b, 0.0};
  for (double w : {0.5, 10.0, 77.0, 300.0}) {
    const cd want = frequency_response_siso(note, w);
    EXPECT_LT(std::abs(frequency_response_siso(c, w) - want) / std::abs(want), 1e-11) << w;
  }
}

TEST(Discretize, ZohRoundTrips) {
  for (const StateSpace& g : {paper_ss("G1500_4"), paper_ss("G1000_4"), mimo_continuous()}) {
    const StateSpace d = c2d(g, 0.005);
    const StateSpace back = d2c(d);
    EXPECT_EQ(back.ts, 0.0);
    EXPECT_LT(rel(back.a, g.a), 1e-10);
    EXPECT_LT(rel(back.b, g.b), 1e-10);
    EXPECT_EQ(back.c, g.c);
    EXPECT_EQ(back.d, g.d);
    const StateSpace again = c2d(back, 0.005);
    EXPECT_LT(rel(again.a, d.a), 1e-12);
    EXPECT_LT(rel(again.b, d.b), 1e-12);
  }
}

TEST(Discretize, ZohRoundTripWithIntegrators) {
  // Eigenvalues at z = 1 (a Jordan block for the double integrator) are fine for the logarithm.
  const StateSpace integrator{mat({{0.0}}), mat({{2.0}}), mat({{1.0}}), mat({{0.0}}), 0.0};
  const StateSpace double_integrator{mat({{0, 1}, {0, 0}}), mat({{0}, {1}}), mat({{1, 0}}),
                                     mat({{0}}), 0.0};
  for (const StateSpace& g : {integrator, double_integrator}) {
    const StateSpace back = d2c(c2d(g, 0.01));
    EXPECT_LT((back.a - g.a).norm(), 1e-12);
    EXPECT_LT(rel(back.b, g.b), 1e-12);
  }
}

TEST(Discretize, TustinRoundTrips) {
  for (double prewarp : {0.0, 50.0}) {
    for (const StateSpace& g : {paper_ss("G1500_4"), mimo_continuous()}) {
      const StateSpace d = c2d(g, 0.005, Discretization::tustin, prewarp);
      const StateSpace back = d2c(d, Discretization::tustin, prewarp);
      EXPECT_LT(rel(back.a, g.a), 1e-10);
      EXPECT_LT(rel(back.b, g.b), 1e-10);
      EXPECT_LT(rel(back.c, g.c), 1e-10);
      EXPECT_LT(rel(back.d, g.d), 1e-10);
      const StateSpace again = c2d(back, 0.005, Discretization::tustin, prewarp);
      EXPECT_LT(rel(again.a, d.a), 1e-12);
      EXPECT_LT(rel(again.b, d.b), 1e-12);
    }
  }
}

TEST(Discretize, D2cOfZohPaperModelReproducesEq25) {
  // algorithms.md §4.2: d2c(c2d(G)) at T = 5 ms gives back the paper's G(s).
  const TransferFunction paper = paper_tf("G_nominal_eq25");
  const StateSpace d = c2d(to_state_space(paper), 0.005);
  // The discrete model is far from the continuous one (poles near z = 1), so this is a real test.
  EXPECT_GT(std::abs(poles(d)(0) - poles(to_state_space(paper))(0)), 0.5);
  const TransferFunction back = to_transfer_function(d2c(d));
  const TransferFunction want = monic(paper.num, paper.den);
  EXPECT_LT(max_coef_rel_diff(back.den, want.den), 1e-10);
  EXPECT_LT(max_coef_rel_diff(back.num, want.num), 1e-10);
}

TEST(Discretize, ZohDiscretisationPolesAreExpOfContinuous) {
  const StateSpace g = paper_ss("G1500_4");
  const Eigen::VectorXcd pc = poles(g);
  std::vector<cd> want;
  for (Eigen::Index i = 0; i < pc.size(); ++i) want.push_back(std::exp(pc(i) * 0.005));
  expect_same_set(poles(c2d(g, 0.005)), want, 1e-13);
}

TEST(Discretize, ZohD2cFailsOnNegativeRealEigenvalue) {
  const StateSpace d{mat({{0.9, 0.0}, {0.0, -0.5}}), mat({{1}, {1}}), mat({{1, 1}}), mat({{0}}),
                     0.005};
  expect_throw_with<NumericalError>(
      [&] { d2c(d); }, "no real ZOH equivalent: eigenvalue z=-0.5 on the negative real axis");
  expect_throw_with<NumericalError>([&] { d2c(d); }, "use Tustin or remove the mode");
  // A pure delay (z = 0) has no logarithm either.
  const StateSpace delay{mat({{0.0}}), mat({{1}}), mat({{1}}), mat({{0}}), 0.005};
  expect_throw_with<NumericalError>([&] { d2c(delay); }, "z=0");
  // Tustin handles the negative real eigenvalue.
  EXPECT_NO_THROW(d2c(d, Discretization::tustin));
}

TEST(Discretize, TustinD2cFailsAtMinusOne) {
  const StateSpace d{mat({{-1.0}}), mat({{1}}), mat({{1}}), mat({{0}}), 0.005};
  expect_throw_with<NumericalError>([&] { d2c(d, Discretization::tustin); }, "-1");
  // c2d Tustin fails for a continuous eigenvalue at s = 2/T.
  const StateSpace c{mat({{400.0}}), mat({{1}}), mat({{1}}), mat({{0}}), 0.0};
  expect_throw_with<NumericalError>([&] { c2d(c, 0.005, Discretization::tustin); }, "2/T");
}

TEST(Discretize, ArgumentErrors) {
  const StateSpace g = paper_ss("G_nominal_eq25");
  const StateSpace d = c2d(g, 0.005);
  EXPECT_THROW(c2d(d, 0.005), InvalidArgument);
  EXPECT_THROW(d2c(g), InvalidArgument);
  EXPECT_THROW(c2d(g, 0.0), InvalidArgument);
  EXPECT_THROW(c2d(g, -1.0), InvalidArgument);
  expect_throw_with<InvalidArgument>([&] { c2d(g, 0.005, Discretization::zoh, 10.0); },
                                     "Tustin only");
  expect_throw_with<InvalidArgument>([&] { c2d(g, 0.005, Discretization::tustin, 700.0); },
                                     "Nyquist");
  expect_throw_with<InvalidArgument>([&] { d2c(d, Discretization::tustin, -1.0); }, "prewarp");
  // Static gains pass through.
  EXPECT_EQ(c2d(static_gain(mat({{2.0}})), 0.01).d, mat({{2.0}}));
  EXPECT_EQ(d2c(static_gain(mat({{2.0}}), 0.01)).d, mat({{2.0}}));
  EXPECT_EQ(c2d(static_gain(mat({{2.0}})), 0.01, Discretization::tustin).ts, 0.01);
  EXPECT_EQ(d2c(static_gain(mat({{2.0}}), 0.01), Discretization::tustin).ts, 0.0);
}

}  // namespace
}  // namespace vvt::lti
