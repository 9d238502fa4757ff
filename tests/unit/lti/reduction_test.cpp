#include "vvt/lti/reduction.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "lti_test_support.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::lti {
namespace {

using namespace vvt::lti::testing;

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Poles of `sys` other than the complex pair nearest `hz` (natural frequency, continuous poles).
std::vector<cd> other_poles(const StateSpace& sys, double hz) {
  const Eigen::VectorXcd p = poles(sys);
  Eigen::Index best = -1;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const cd s = sys.is_discrete() ? std::log(p(i)) / sys.ts : p(i);
    if (s.imag() <= 0.0) continue;
    const cd sb = best < 0 ? cd(0) : (sys.is_discrete() ? std::log(p(best)) / sys.ts : p(best));
    if (best < 0 || std::abs(std::abs(s) / kTwoPi - hz) < std::abs(std::abs(sb) / kTwoPi - hz))
      best = i;
  }
  std::vector<cd> out;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (i == best || std::abs(p(i) - std::conj(p(best))) < 1e-12 * std::abs(p(best))) continue;
    out.push_back(p(i));
  }
  return out;
}

TEST(RemoveResonance, PaperG1500KeepsDcGainAndTheSlowPair) {
  const double resonance_hz =
      vvt::testing::paper_numbers().at("models").at("G1500_4").at("resonance_Hz").get<double>();
  const StateSpace g = paper_ss("G1500_4");
  const ResonanceRemoval r = remove_resonance(g, 12.5);
  ASSERT_EQ(r.reduced.order(), 2);
  EXPECT_EQ(r.reduced.ts, 0.0);
  EXPECT_NEAR(r.removed_frequency_hz, resonance_hz, 5e-4 * resonance_hz);
  EXPECT_GT(r.removed_damping, 0.0);
  EXPECT_LT(r.removed_damping, 0.2);
  const double dc = dc_gain(g)(0, 0);
  EXPECT_NEAR(dc_gain(r.reduced)(0, 0), dc, 1e-12 * std::abs(dc));
  expect_same_set(poles(r.reduced), other_poles(g, resonance_hz), 1e-10);
  // The removed pair's frequency and damping are those of an actual pole of G1500_4.
  const cd s =
      std::polar(kTwoPi * r.removed_frequency_hz, std::numbers::pi - std::acos(r.removed_damping));
  EXPECT_LT(std::abs(polyval(paper_tf("G1500_4").den, s)) /
                std::abs(polyval(paper_tf("G1500_4").den, s * 1.01)),
            1e-8);
}

TEST(RemoveResonance, TruncationWithoutDcCorrectionMatchesModalSum) {
  // Without residualisation the reduced model is the slow modal part: G - G_removed, where the
  // removed part vanishes at infinity, so D is unchanged and the DC gain moves.
  const StateSpace g = paper_ss("G1500_4");
  const ResonanceRemoval kept = remove_resonance(g, 12.255, true);
  const ResonanceRemoval plain = remove_resonance(g, 12.255, false);
  EXPECT_EQ(plain.reduced.d, g.d);
  EXPECT_GT(std::abs(dc_gain(plain.reduced)(0, 0) - dc_gain(g)(0, 0)),
            1e-3 * std::abs(dc_gain(g)(0, 0)));
  // Both share A, B, C; their difference is a constant (the residualised D).
  EXPECT_EQ(plain.reduced.a, kept.reduced.a);
  for (double w : {0.5, 5.0, 30.0}) {
    const cd diff =
        frequency_response_siso(kept.reduced, w) - frequency_response_siso(plain.reduced, w);
    EXPECT_LT(std::abs(diff - (kept.reduced.d(0, 0) - plain.reduced.d(0, 0))),
              1e-10 * std::abs(diff));
  }
}

TEST(RemoveResonance, ReducedModelCloseToPlantAtLowFrequency) {
  // Below the resonance the modal reduction follows the full model closely.
  const StateSpace g = paper_ss("G1500_4");
  const StateSpace r = remove_resonance(g, 12.255).reduced;
  for (double w : log_frequencies_rad(0.01, 2.0, 20)) {
    const cd full = frequency_response_siso(g, w);
    EXPECT_LT(std::abs(frequency_response_siso(r, w) - full) / std::abs(full), 0.1)
        << w / kTwoPi << " Hz";
  }
}

TEST(RemoveResonance, DiscreteModel) {
  const StateSpace g = paper_ss("G1500_4");
  const StateSpace d = c2d(g, 0.005);
  const ResonanceRemoval r = remove_resonance(d, 12.255);
  ASSERT_EQ(r.reduced.order(), 2);
  EXPECT_EQ(r.reduced.ts, 0.005);
  const double dc = dc_gain(d)(0, 0);
  EXPECT_NEAR(dc_gain(r.reduced)(0, 0), dc, 1e-12 * std::abs(dc));
  expect_same_set(poles(r.reduced), other_poles(d, 12.255), 1e-12);
  // Frequency and damping agree with the continuous model's pole.
  const ResonanceRemoval rc = remove_resonance(g, 12.255);
  EXPECT_NEAR(r.removed_frequency_hz, rc.removed_frequency_hz, 1e-9 * rc.removed_frequency_hz);
  EXPECT_NEAR(r.removed_damping, rc.removed_damping, 1e-9);
}

TEST(RemoveResonance, MimoSystemWithThreeModes) {
  // Block-diagonal modes at 1 Hz, 12 Hz and a real pole, rotated: removal of the 12 Hz mode leaves
  // the 1 Hz pair and the real pole, and keeps the 2x2 DC gain.
  const double w1 = kTwoPi * 1.0, w2 = kTwoPi * 12.0;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(5, 5);
  a.block(0, 0, 2, 2) = mat({{-0.5, w1}, {-w1, -0.5}});
  a.block(2, 2, 2, 2) = mat({{-3.0, w2}, {-w2, -3.0}});
  a(4, 4) = -2.0;
  a(0, 3) = 5.0;  // coupling, so the modes are not trivially separated
  a(2, 4) = -7.0;
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(mat({{2, 1, 0, 3, 1},
                                                                       {1, -3, 2, 0, 0},
                                                                       {0, 2, 4, -1, 1},
                                                                       {1, 0, -1, 2, -2},
                                                                       {0, 1, 1, 0, 3}}))
                                .householderQ();
  const StateSpace s{q.transpose() * a * q,
                     q.transpose() * mat({{1, 0}, {0, 1}, {1, 1}, {0.5, -1}, {1, 2}}),
                     mat({{1, 0, 1, 0, 1}, {0, 1, 0, 1, -1}}) * q, mat({{0.1, 0}, {0, 0}}), 0.0};
  const ResonanceRemoval r = remove_resonance(s, 11.0, true, 0.2);
  EXPECT_EQ(r.reduced.order(), 3);
  EXPECT_NEAR(r.removed_frequency_hz, std::hypot(3.0, w2) / kTwoPi, 1e-10);
  EXPECT_LT((dc_gain(r.reduced) - dc_gain(s)).norm(), 1e-12 * dc_gain(s).norm());
  expect_same_set(poles(r.reduced), {cd(-0.5, w1), cd(-0.5, -w1), cd(-2.0, 0)}, 1e-12);
}

TEST(RemoveResonance, SecondOrderLeavesItsDcGain) {
  // Removing the only pair of w^2 / (s^2 + 2 z w s + w^2) leaves the static gain 1 (or 0 without
  // residualisation).
  const double w = 2 * std::numbers::pi * 5.0;
  const StateSpace g = to_state_space({vec({w * w}), vec({1, 2 * 0.1 * w, w * w}), 0.0});
  const ResonanceRemoval r = remove_resonance(g, 5.0);
  EXPECT_EQ(r.reduced.order(), 0);
  EXPECT_NEAR(r.reduced.d(0, 0), 1.0, 1e-13);
  EXPECT_NEAR(r.removed_frequency_hz, 5.0, 1e-12);
  EXPECT_NEAR(r.removed_damping, 0.1, 1e-12);
  EXPECT_EQ(remove_resonance(g, 5.0, false).reduced.d(0, 0), 0.0);
}

TEST(RemoveResonance, Errors) {
  const StateSpace g = paper_ss("G1500_4");
  expect_throw_with<InvalidArgument>([&] { remove_resonance(g, 40.0, true, 0.5); },
                                     "nearest is at 12.2");
  expect_throw_with<InvalidArgument>([&] { remove_resonance(g, -1.0); }, "target");
  const StateSpace real_poles = to_state_space({vec({1}), polymul(vec({1, 1}), vec({1, 2})), 0.0});
  expect_throw_with<InvalidArgument>([&] { remove_resonance(real_poles, 1.0); }, "no oscillatory");
  expect_throw_with<InvalidArgument>(
      [&] {
        remove_resonance(to_state_space({vec({1}), vec({1, 1}), 0.0}), 1.0);
      },
      "order 1");
}

}  // namespace
}  // namespace vvt::lti

namespace vvt::lti {
namespace {

using namespace vvt::lti::testing;

// Closed-form Gramians of a diagonal continuous system: W_ij = v_i v_j / -(a_i + a_j).
Eigen::MatrixXd diagonal_gramian(const Eigen::VectorXd& a, const Eigen::VectorXd& v) {
  Eigen::MatrixXd w(a.size(), a.size());
  for (Eigen::Index i = 0; i < a.size(); ++i)
    for (Eigen::Index j = 0; j < a.size(); ++j) w(i, j) = v(i) * v(j) / -(a(i) + a(j));
  return w;
}

// max over a frequency grid of |G1 - G2| (SISO) / sigma_max (MIMO).
double max_error_on_grid(const StateSpace& g1, const StateSpace& g2, double f_hi_hz) {
  double worst = 0.0;
  for (double w : log_frequencies_rad(1e-3, f_hi_hz, 400)) {
    const Eigen::MatrixXcd e = frequency_response(g1, w) - frequency_response(g2, w);
    worst = std::max(worst, Eigen::JacobiSVD<Eigen::MatrixXcd>(e).singularValues()(0));
  }
  const Eigen::MatrixXd e0 =
      frequency_response(g1, 0.0).real() - frequency_response(g2, 0.0).real();
  return std::max(worst, Eigen::JacobiSVD<Eigen::MatrixXd>(e0).singularValues()(0));
}

TEST(BalancedTruncation, FirstOrderHankelValue) {
  // c b / (s - a): sigma = |c b| / (2 |a|).  Discrete: |c b| / (1 - a^2).
  const StateSpace c{mat({{-4.0}}), mat({{2.0}}), mat({{3.0}}), mat({{0.0}}), 0.0};
  EXPECT_NEAR(balanced_truncation(c, 1).hankel_singular_values(0), 6.0 / 8.0, 1e-15);
  const StateSpace d{mat({{0.6}}), mat({{2.0}}), mat({{3.0}}), mat({{0.0}}), 0.1};
  EXPECT_NEAR(balanced_truncation(d, 1).hankel_singular_values(0), 6.0 / (1 - 0.36), 1e-14);
}

TEST(BalancedTruncation, HankelValuesOfDiagonalSystemAndInvariance) {
  // Two real modes: sigma^2 = eigenvalues of Wc Wo (closed-form Gramians, 2x2 quadratic).
  const Eigen::Vector2d a(-1.0, -5.0), b(1.0, 2.0), c(3.0, -1.0);
  const Eigen::Matrix2d p = diagonal_gramian(a, b) * diagonal_gramian(a, c);
  const double tr = p.trace(), det = p.determinant();
  const double l1 = (tr + std::sqrt(tr * tr - 4 * det)) / 2, l2 = det / l1;
  const StateSpace s{a.asDiagonal(), b, c.transpose(), mat({{0.0}}), 0.0};
  const auto h = balanced_truncation(s, 2).hankel_singular_values;
  EXPECT_NEAR(h(0), std::sqrt(l1), 1e-14);
  EXPECT_NEAR(h(1), std::sqrt(l2), 1e-14);
  // Hankel values do not depend on the state coordinates.
  const Eigen::Matrix2d t = mat({{2.0, 1.0}, {0.5, 3.0}});
  const StateSpace st{t.inverse() * s.a * t, t.inverse() * s.b, s.c * t, s.d, 0.0};
  const auto ht = balanced_truncation(st, 1).hankel_singular_values;
  EXPECT_NEAR(ht(0), h(0), 1e-13);
  EXPECT_NEAR(ht(1), h(1), 1e-13);
}

TEST(BalancedTruncation, ReducedModelIsBalancedAndMeetsTheBound) {
  for (const char* name : {"G1500_4", "G1000_4"}) {
    const StateSpace g = paper_ss(name);
    for (int order : {1, 2, 3}) {
      const BalancedReduction r = balanced_truncation(g, order);
      ASSERT_EQ(r.reduced.order(), order);
      const Eigen::VectorXd& h = r.hankel_singular_values;
      EXPECT_NEAR(r.error_bound, 2.0 * h.tail(4 - order).sum(), 1e-14 * r.error_bound);
      // Truncated model of a balanced realisation: its Gramians are diag(sigma_1..sigma_r).
      const auto reduced_hsv = balanced_truncation(r.reduced, order).hankel_singular_values;
      for (int i = 0; i < order; ++i)
        EXPECT_NEAR(reduced_hsv(i), h(i), 1e-8 * h(0)) << name << " " << order;
      const double err = max_error_on_grid(g, r.reduced, 200.0);
      EXPECT_LE(err, r.error_bound * (1 + 1e-9)) << name << " order " << order;
      // ...and the error is not trivially small: at least the first discarded Hankel value is
      // reached somewhere near (the H-infinity error is >= sigma_{r+1}; the grid may miss the
      // peak).
      EXPECT_GT(err, 0.5 * h(order)) << name << " order " << order;
    }
  }
}

TEST(BalancedTruncation, SingularPerturbationMatchesDcGain) {
  const StateSpace g = paper_ss("G1500_4");
  const double dc = dc_gain(g)(0, 0);
  for (int order : {1, 2, 3}) {
    const BalancedReduction r = balanced_truncation(g, order, true);
    ASSERT_EQ(r.reduced.order(), order);
    EXPECT_NEAR(dc_gain(r.reduced)(0, 0), dc, 1e-10 * std::abs(dc)) << order;
    EXPECT_LE(max_error_on_grid(g, r.reduced, 200.0), r.error_bound * (1 + 1e-9)) << order;
    // Plain truncation does not keep the DC gain.
    EXPECT_GT(std::abs(dc_gain(balanced_truncation(g, order).reduced)(0, 0) - dc),
              1e-6 * std::abs(dc));
  }
  // Discrete SPA keeps G(1).
  const StateSpace d = c2d(g, 0.005);
  const BalancedReduction rd = balanced_truncation(d, 2, true);
  EXPECT_EQ(rd.reduced.ts, 0.005);
  EXPECT_NEAR(dc_gain(rd.reduced)(0, 0), dc_gain(d)(0, 0), 1e-9 * std::abs(dc));
}

TEST(BalancedTruncation, DiscreteMimoBound) {
  const StateSpace s{mat({{0.5, 0.3, 0.0}, {-0.2, 0.7, 0.1}, {0.0, 0.0, -0.4}}),
                     mat({{1, 0}, {0, 1}, {1, 1}}), mat({{1, 0, 1}, {0, 1, -0.5}}),
                     mat({{0, 0}, {0, 0}}), 0.01};
  const BalancedReduction r = balanced_truncation(s, 1);
  EXPECT_LE(max_error_on_grid(s, r.reduced, 50.0), r.error_bound * (1 + 1e-9));
  EXPECT_EQ(r.reduced.inputs(), 2);
  EXPECT_EQ(r.reduced.outputs(), 2);
  // Full order reproduces the system.
  const StateSpace full = balanced_truncation(s, 3).reduced;
  EXPECT_LT(max_error_on_grid(s, full, 50.0), 1e-12);
}

TEST(BalancedTruncation, Errors) {
  const StateSpace unstable = to_state_space({vec({1}), vec({1, -1}), 0.0});
  expect_throw_with<InvalidArgument>([&] { balanced_truncation(unstable, 1); }, "not stable");
  const StateSpace g = paper_ss("G1500_2");
  EXPECT_THROW(balanced_truncation(g, 3), InvalidArgument);
  EXPECT_THROW(balanced_truncation(g, -1), InvalidArgument);
  // A non-minimal system (an uncontrollable mode) cannot be kept at full order.
  const StateSpace nonminimal{mat({{-1, 0}, {0, -2}}), mat({{1}, {0}}), mat({{1, 1}}), mat({{0}}),
                              0.0};
  expect_throw_with<NumericalError>([&] { balanced_truncation(nonminimal, 2); },
                                    "numerically minimal order 1");
  EXPECT_NEAR(balanced_truncation(nonminimal, 1, true).reduced.a(0, 0), -1.0, 1e-12);
  // Order 0: D alone, or the DC gain with matching.
  EXPECT_EQ(balanced_truncation(g, 0).reduced.d, g.d);
  EXPECT_NEAR(balanced_truncation(g, 0, true).reduced.d(0, 0), dc_gain(g)(0, 0),
              1e-10 * dc_gain(g)(0, 0));
}

}  // namespace
}  // namespace vvt::lti
