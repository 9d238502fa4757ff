// algorithms.md §8 item 4: q-Markov Cover exactness on noise-free data and its behaviour on noisy
// Markov parameters; order selection.
#include <gtest/gtest.h>

#include <cmath>

#include "ident_test_support.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/qmarkov_cover.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::ident {
namespace {

using vvt::testing::closed_loop;
using vvt::testing::markov;
using vvt::testing::paper_plant_5ms;
using vvt::testing::response;

TEST(QMarkovCover, NoiseFreeDataAreMatchedExactly) {
  const lti::StateSpace truth = closed_loop(paper_plant_5ms(), 0.02);
  const Eigen::VectorXd h = markov(truth, 3000);  // decayed far below 1e-16
  const int q = 30;
  const Eigen::VectorXd r = covariance_parameters(h, q);
  CoverOptions o;
  o.q = q;
  o.refine = false;
  const CoverResult cover = q_markov_cover(h, r, o);
  EXPECT_EQ(cover.order, 2);
  EXPECT_EQ(cover.suggestion.order, 2);
  EXPECT_NEAR(cover.eigenvalues(0), 4.5e-2, 0.1e-2);
  EXPECT_NEAR(cover.eigenvalues(1), 1.1e-3, 0.1e-3);
  EXPECT_LT(std::abs(cover.eigenvalues(2)), 1e-15);
  const lti::StateSpace& m = cover.model;
  const Eigen::VectorXd hm = markov(m, 3000);
  EXPECT_LT((hm.head(q) - h.head(q)).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::VectorXd rm = covariance_parameters(hm, q);
  EXPECT_LT((rm - r).cwiseAbs().maxCoeff(), 1e-12);
  // State covariance X = A X A' + B B' is the identity.
  const Eigen::MatrixXd x_residual =
      m.a * m.a.transpose() + m.b * m.b.transpose() - Eigen::MatrixXd::Identity(2, 2);
  EXPECT_LT(x_residual.norm(), 1e-10);
  for (double f : {0.1, 1.0, 5.0, 20.0, 80.0}) {
    const double w = 2.0 * M_PI * f;
    EXPECT_LT(std::abs(response(m, w) - response(truth, w)) / std::abs(response(truth, w)), 1e-9);
  }
}

TEST(QMarkovCover, HankelDataMatrixKeepsTheRankOfATruncatedResponse) {
  const lti::StateSpace truth = closed_loop(paper_plant_5ms(), 0.02);
  const Eigen::VectorXd h = markov(truth, 200);  // truncated where |h| is still ~1e-4
  CoverOptions o;
  o.q = 40;
  o.order = 2;
  const CoverResult cover = q_markov_cover_from_data_matrix(h, hankel_data_matrix(h, 40), o);
  EXPECT_LT(std::abs(cover.eigenvalues(2)), 1e-14 * cover.eigenvalues(0));
  for (double f : {0.1, 1.0, 5.0}) {
    const double w = 2.0 * M_PI * f;
    EXPECT_LT(
        std::abs(response(cover.model, w) - response(truth, w)) / std::abs(response(truth, w)),
        1e-9);
  }
}

TEST(QMarkovCover, NoisyMarkovParametersGiveAStableSecondOrderModel) {
  const lti::StateSpace truth = closed_loop(paper_plant_5ms(), 0.02);
  const Eigen::VectorXd h = markov(truth, 1000);
  PortableRandom rng(7);
  const double sigma = 2e-5;
  Eigen::VectorXd noisy = h;
  for (Eigen::Index i = 0; i < noisy.size(); ++i) noisy(i) += sigma * rng.normal();
  CoverOptions o;
  o.q = 30;
  const CoverResult cover = q_markov_cover(noisy, covariance_parameters(noisy, 30), o);
  EXPECT_EQ(cover.order, 2);
  const Eigen::VectorXcd poles = cover.model.a.eigenvalues();
  EXPECT_LT(poles.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_NEAR(std::abs(poles(0)), 0.98123, 3e-4);
  const Eigen::VectorXd hm = markov(cover.model, 1000);
  const double rms = std::sqrt((hm - h).squaredNorm() / static_cast<double>(h.size()));
  EXPECT_LT(rms, 2.0 * sigma);  // at the noise level
}

TEST(QMarkovCover, OrderSuggestionAtTheLargestGap) {
  Eigen::VectorXd lambda(6);
  lambda << 1.0, 0.5, 1e-4, 5e-5, 1e-5, 8e-6;
  EXPECT_EQ(suggest_order(lambda, 5).order, 2);
  EXPECT_NEAR(suggest_order(lambda, 5).gap_ratio, 5000.0, 1e-9);
  lambda << 1.0, 0.5, 0.2, 0.0, 0.0, 0.0;
  EXPECT_EQ(suggest_order(lambda, 5).order, 3);
  EXPECT_TRUE(std::isinf(suggest_order(lambda, 5).gap_ratio));
  // No gap reaches kOrderGapRatio: the largest one.
  lambda << 1.0, 0.5, 0.1, 0.05, 0.02, 0.01;
  EXPECT_EQ(suggest_order(lambda, 5).order, 2);
  EXPECT_NEAR(suggest_order(lambda, 5).gap_ratio, 5.0, 1e-12);
}

// The data-matrix eigenvalues of `vvtctl simulate --plan prbs_id --rpm 1500 --oil-psi 60`
// (seed 1, identified with the defaults): the phaser is 2nd order, and both its gaps are clear
// (63x and 13x); the largest-gap rule alone chose 1.
TEST(QMarkovCover, OrderSuggestionTakesTheLastClearGap) {
  Eigen::VectorXd lambda(10);  // the first 10 of q = 60
  lambda << 420.678, 6.70727, 0.513306, 0.503895, 0.457669, 0.424817, 0.105694, 0.102186, 0.0930592,
      0.0923064;
  const OrderSuggestion s = suggest_order(lambda, 8);
  EXPECT_EQ(s.order, 2);
  EXPECT_NEAR(s.gap_ratio, 6.70727 / 0.513306, 1e-9);
  // 0.424817 / 0.105694 = 4.0 < 10: the noise floor's steps are not modes.
  EXPECT_EQ(suggest_order(lambda, 1).order, 1);
}

TEST(QMarkovCover, NonIdentifiableDataAreRejected) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(100);
  CoverOptions o;
  o.q = 20;
  EXPECT_THROW(q_markov_cover(zero, covariance_parameters(zero, 20), o), DataError);
  const lti::StateSpace truth = closed_loop(paper_plant_5ms(), 0.02);
  const Eigen::VectorXd h = markov(truth, 3000);
  o.order = 4;  // the data have rank 2
  EXPECT_THROW(q_markov_cover(h, covariance_parameters(h, 20), o), DataError);
  o.order = 2;
  o.q = 2;  // q must exceed the order
  EXPECT_THROW(q_markov_cover(h, covariance_parameters(h, 2), o), DataError);
}

}  // namespace
}  // namespace vvt::ident
