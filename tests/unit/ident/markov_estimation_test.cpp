// algorithms.md §8 item 3: exact multirate deconvolution, its gcd condition, the offset caveat and
// the least-squares fallback, on the paper's 5 ms closed loop (G_nominal_eq25 ZOH, K = 0.02).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>

#include "ident_test_support.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/markov_estimation.hpp"
#include "vvt/ident/prbs.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::ident {
namespace {

using vvt::testing::closed_loop;
using vvt::testing::markov;
using vvt::testing::paper_plant_5ms;
using vvt::testing::simulate_siso;

struct Experiment {
  Eigen::VectorXd u;  // anti-periodic inverse PRBS, steady state from index 0
  Eigen::VectorXd y;  // fast-rate output
  Eigen::VectorXd f;  // alternating-folded impulse response
  Eigen::VectorXd h;
  int m = 0;
};

// The loop driven by `periods` inverse-PRBS periods after `settle` periods; returned from the end
// of the settling, so e is anti-periodic and y in steady state.
Experiment run(int order, int periods, int settle = 4) {
  const lti::StateSpace h = closed_loop(paper_plant_5ms(), 0.02);
  Experiment ex;
  ex.m = prbs_length(order);
  const Eigen::VectorXd u = inverse_prbs({order, 1.0, 1, settle + periods});
  const Eigen::VectorXd y = simulate_siso(h, u);
  const Eigen::Index start = static_cast<Eigen::Index>(settle) * 2 * ex.m;
  ex.u = u.tail(u.size() - start);
  ex.y = y.tail(y.size() - start);
  ex.h = markov(h, 6 * ex.m);
  ex.f = Eigen::VectorXd::Zero(ex.m);
  for (int l = 0; l < ex.m; ++l) {
    for (int r = 0; l + r * ex.m < ex.h.size(); ++r)
      ex.f(l) += (r % 2 == 0 ? 1 : -1) * ex.h(l + r * ex.m);
  }
  return ex;
}

void slow_samples(const Experiment& ex, int n, int phase, Eigen::VectorXi& ticks,
                  Eigen::VectorXd& y, double offset = 0.0, int periods = 1) {
  ticks.resize(ex.m * periods);
  y.resize(ex.m * periods);
  for (int j = 0; j < ex.m * periods; ++j) {
    ticks(j) = n * j + phase;
    y(j) = ex.y(ticks(j)) + offset;
  }
}

TEST(ExactCorrelation, ClosedLoopPolesOfTheTestCase) {
  const lti::StateSpace h = closed_loop(paper_plant_5ms(), 0.02);
  const Eigen::VectorXcd p = h.a.eigenvalues();
  EXPECT_NEAR(std::abs(p(0)), 0.98123, 5e-6);
  EXPECT_NEAR(std::abs(p(1)), 0.98123, 5e-6);
}

TEST(ExactCorrelation, RecoversFoldedResponseForCoprimeRates) {
  const Experiment ex = run(9, 3);
  for (int n : {1, 4, 6}) {
    for (int phase : {0, n - 1}) {
      Eigen::VectorXi ticks;
      Eigen::VectorXd y;
      slow_samples(ex, n, phase, ticks, y);
      const Eigen::VectorXd f = exact_correlation_markov(ex.u, ex.m, 1.0, ticks, y, 0.0, ex.m);
      EXPECT_LT((f - ex.f).cwiseAbs().maxCoeff(), 1e-12) << "N = " << n << " phase " << phase;
    }
  }
  EXPECT_GT(ex.h.cwiseAbs().maxCoeff(), 4e-3);
}

TEST(ExactCorrelation, RefusesNonCoprimeRateRatio) {
  const Experiment ex = run(10, 3);  // m = 1023, gcd(6, 1023) = 3
  Eigen::VectorXi ticks;
  Eigen::VectorXd y;
  slow_samples(ex, 6, 0, ticks, y);
  EXPECT_THROW(exact_correlation_markov(ex.u, ex.m, 1.0, ticks, y, 0.0, 200), DataError);
}

TEST(ExactCorrelation, OffsetBreaksTheClosedFormForEvenRatios) {
  const Experiment ex = run(9, 6);
  Eigen::VectorXi ticks;
  Eigen::VectorXd y;
  slow_samples(ex, 4, 1, ticks, y, 25.0);
  const Eigen::VectorXd wrong = exact_correlation_markov(ex.u, ex.m, 1.0, ticks, y, 0.0, ex.m);
  // The error is exactly y_op / a in every f_tau (algorithms.md §2.2).
  EXPECT_NEAR((wrong - ex.f).cwiseAbs().minCoeff(), 25.0, 1e-9);
  EXPECT_NEAR((wrong - ex.f).cwiseAbs().maxCoeff(), 25.0, 1e-9);
  // Subtracting the operating point restores it; for odd N it cancels by itself.
  const Eigen::VectorXd right = exact_correlation_markov(ex.u, ex.m, 1.0, ticks, y, 25.0, ex.m);
  EXPECT_LT((right - ex.f).cwiseAbs().maxCoeff(), 1e-11);
  // For odd N the residues mod 2m are all visited by 2m slow samples, so y_op cancels there.
  slow_samples(ex, 5, 2, ticks, y, 25.0, 2);
  EXPECT_TRUE(operating_point_cancels(5, ticks.size(), ex.m));
  const Eigen::VectorXd odd =
      exact_correlation_markov(ex.u, ex.m, 1.0, ticks, y, std::nullopt, ex.m);
  EXPECT_LT((odd - ex.f).cwiseAbs().maxCoeff(), 1e-11);
}

// Issue 14: over an odd number of m-sample blocks an odd N does not cancel y_op, and an even N
// never does (identify() assumed y_op = 0 and returned a plant 100 % wrong at 14 deg). The
// operating point is now estimated with the response (a constant column in the closed-form
// normal equations), at every stride and block count (next test); with all m lags (no truncation)
// it is exact for odd N over two blocks or more, and refused where the data cannot separate it:
// one block (m equations for m + 1 unknowns) and even N (the constant is the alternating sum of
// the lag regressors there).
TEST(ExactCorrelation, EstimatesAnUnknownOffsetAtAnyStrideAndBlockCount) {
  const Experiment ex = run(10, 13);  // m = 1023 = 3 11 31, coprime to 1, 2, 4, 5, 7, 8
  Eigen::VectorXi ticks;
  Eigen::VectorXd y;
  for (int n : {1, 5, 7}) {
    for (int blocks : {2, 3}) {
      slow_samples(ex, n, 1, ticks, y, 14.0, blocks);
      EXPECT_EQ(operating_point_cancels(n, ticks.size(), ex.m), blocks == 2);
      const ExactCorrelationFit fit =
          exact_correlation_fit(ex.u, ex.m, 1.0, ticks, y, std::nullopt, ex.m);
      EXPECT_TRUE(fit.offset_estimated);
      EXPECT_NEAR(fit.offset, 14.0, 1e-9) << "N = " << n << ", " << blocks << " blocks";
      EXPECT_LT((fit.f - ex.f).cwiseAbs().maxCoeff(), 1e-11) << "N = " << n;
      EXPECT_GE(fit.condition, ex.m + 1.0 - 1e-6) << "N = " << n;
      EXPECT_LT(fit.condition, 1e6) << "N = " << n;
      if (blocks == 2) {
        EXPECT_NEAR(fit.offset_schur, 1.0, 1e-12);
      }
      // Taking y_op = 0 instead is wrong by far more than the response itself (where it does not
      // cancel) ...
      const Eigen::VectorXd zero = exact_correlation_markov(ex.u, ex.m, 1.0, ticks, y, 0.0, ex.m);
      if (blocks == 3) {
        EXPECT_GT((zero - ex.f).cwiseAbs().maxCoeff(), ex.f.cwiseAbs().maxCoeff()) << "N = " << n;
      }
      // ... and the given one is exact.
      const Eigen::VectorXd known = exact_correlation_markov(ex.u, ex.m, 1.0, ticks, y, 14.0, ex.m);
      EXPECT_LT((known - ex.f).cwiseAbs().maxCoeff(), 1e-11) << "N = " << n;
    }
  }
  // Even N, or a single block, with all m lags: not identifiable, refused with the reason.
  for (const auto& [n, blocks] : {std::pair{2, 2}, {4, 2}, {8, 3}, {1, 1}, {5, 1}, {4, 1}}) {
    slow_samples(ex, n, 1, ticks, y, 14.0, blocks);
    EXPECT_FALSE(operating_point_cancels(n, ticks.size(), ex.m));
    try {
      exact_correlation_markov(ex.u, ex.m, 1.0, ticks, y, std::nullopt, ex.m);
      ADD_FAILURE() << "expected DataError for N = " << n << ", " << blocks << " blocks";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find("not identifiable"), std::string::npos) << e.what();
    }
  }
}

// With fewer lags than m the constant is identifiable at every stride (Schur complement
// 1 - L / (m (m + 1 - L)) at even N). The closed form is then exactly least squares over the same
// instants (its Gram matrix is known exactly): the QR / normal-equation solver is the oracle.
TEST(ExactCorrelation, TruncatedFitWithOffsetIsLeastSquaresAtEveryStride) {
  const Experiment ex = run(11, 13);  // m = 2047, coprime to 1..8
  const int lags = 400;               // |pole|^400 = 5e-4: the response has decayed
  Eigen::VectorXd u_ext(ex.u.size() + 2 * ex.m);
  u_ext << ex.u.tail(2 * ex.m), ex.u;  // the same steady state before index 0
  for (int n : {1, 2, 3, 4, 5, 6, 7, 8}) {
    for (int blocks : {1, 2, 3}) {
      Eigen::VectorXi ticks;
      Eigen::VectorXd y;
      slow_samples(ex, n, n - 1, ticks, y, 14.0, blocks);
      const ExactCorrelationFit fit =
          exact_correlation_fit(ex.u, ex.m, 1.0, ticks, y, std::nullopt, lags);
      OutputInstants in;
      in.tick = ticks.array() + 2 * ex.m;
      in.frac = Eigen::VectorXd::Zero(ticks.size());
      in.y = y;
      LeastSquaresOptions o;
      o.first_lag = 0;
      o.lags = lags;
      const MarkovFit ls = least_squares_markov(u_ext, in, o);
      ASSERT_EQ(ls.samples_used, ticks.size());
      const std::string where = "N = " + std::to_string(n) + ", " + std::to_string(blocks);
      EXPECT_LT((fit.f - ls.h).cwiseAbs().maxCoeff(), 1e-10) << where;
      EXPECT_NEAR(fit.offset, ls.offset, 1e-8) << where;
      EXPECT_NEAR(fit.offset, 14.0, 1e-3) << where;
      EXPECT_LT((fit.f - ex.f.head(lags)).cwiseAbs().maxCoeff(), 2e-5) << where;
      EXPECT_GT(fit.offset_schur, 0.5) << where;
      EXPECT_LT(fit.condition, 1e4) << where;
    }
  }
}

TEST(LeastSquaresMarkov, ConstantTermFixesTheOffset) {
  const Experiment ex = run(9, 2);
  OutputInstants in;
  const int n = 4, count = 2 * ex.m * 2 / n;
  in.tick.resize(count);
  in.frac = Eigen::VectorXd::Zero(count);
  in.y.resize(count);
  for (int j = 0; j < count; ++j) {
    in.tick(j) = n * j + 1;
    in.y(j) = ex.y(in.tick(j)) + 25.0;
  }
  // The record before index 0 is the same steady state, so regressors at negative lags exist.
  Eigen::VectorXd u(ex.u.size() + 2 * ex.m);
  u << ex.u.tail(2 * ex.m), ex.u;
  in.tick.array() += 2 * ex.m;
  LeastSquaresOptions o;
  o.first_lag = 0;
  o.lags = 150;
  const MarkovFit fit = least_squares_markov(u, in, o);
  EXPECT_NEAR(fit.offset, 25.0, 1e-5);
  EXPECT_LT((fit.h - ex.h.head(150)).cwiseAbs().maxCoeff(), 2e-6);
}

TEST(LeastSquaresMarkov, HandlesNonCoprimeRatioLessAccurately) {
  const Experiment ex = run(10, 2);
  OutputInstants in;
  const int n = 6, count = static_cast<int>(ex.u.size()) / n;
  in.tick.resize(count);
  in.frac = Eigen::VectorXd::Zero(count);
  in.y.resize(count);
  for (int j = 0; j < count; ++j) {
    in.tick(j) = n * j;
    in.y(j) = ex.y(in.tick(j));
  }
  Eigen::VectorXd u(ex.u.size() + 2 * ex.m);
  u << ex.u.tail(2 * ex.m), ex.u;
  in.tick.array() += 2 * ex.m;
  LeastSquaresOptions o;
  o.first_lag = 0;
  o.lags = 300;
  const MarkovFit fit = least_squares_markov(u, in, o);
  const double err = (fit.h - ex.h.head(300)).cwiseAbs().maxCoeff();
  EXPECT_LT(err, 2e-4);
}

TEST(LeastSquaresMarkov, OffGridInstantsUseInterpolatedRegressors) {
  // A 100-tap FIR map read between ticks: y(k + a) := (1 - a) y(k) + a y(k + 1) is the model of
  // every off-grid instant, so the tick-grid Markov parameters come back exactly.
  const Eigen::VectorXd u = inverse_prbs({9, 1.0, 1, 6});
  Eigen::VectorXd h(100);
  for (int l = 0; l < 100; ++l) h(l) = l == 0 ? 0.0 : std::exp(-0.05 * l) * std::sin(0.2 * l);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(u.size());
  for (Eigen::Index k = 99; k < u.size(); ++k) y(k) = h.dot(u.segment(k - 99, 100).reverse());
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(800, 0.6, 0.6 + 799.0 / 30.0);
  OutputInstants in = place_on_grid(t, Eigen::VectorXd::Zero(800), 0.005);  // 33.3 ms, off grid
  for (Eigen::Index j = 0; j < 800; ++j) {
    const double a = in.frac(j);
    in.y(j) = (1.0 - a) * y(in.tick(j)) + a * y(in.tick(j) + 1) + 3.0;
  }
  EXPECT_GT(in.frac.maxCoeff(), 0.6);
  LeastSquaresOptions o;
  o.first_lag = 1;
  o.lags = 99;
  const MarkovFit fit = least_squares_markov(u, in, o);
  EXPECT_LT((fit.h - h).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_NEAR(fit.offset, 3.0, 1e-10);
}

TEST(InstrumentalVariableMarkov, RecoversAnFirPlantInsideAFeedbackLoop) {
  // u = e - 0.5 * (filtered y) + noise correlated with the output noise: plain LS on u would be
  // biased, the instrument e is not. Noise-free outputs: the equations are exact.
  const Eigen::VectorXd e = inverse_prbs({9, 1.0, 1, 8});
  Eigen::VectorXd g(80);
  for (int l = 0; l < 80; ++l) g(l) = l == 0 ? 0.0 : std::exp(-0.06 * l) * std::cos(0.15 * l);
  Eigen::VectorXd u(e.size()), y = Eigen::VectorXd::Zero(e.size());
  for (Eigen::Index k = 0; k < e.size(); ++k) {
    for (int l = 1; l < 80 && l <= k; ++l) y(k) += g(l) * u(k - l);
    u(k) = e(k) - 0.5 * (k > 0 ? y(k - 1) : 0.0);
  }
  for (int stride : {4, 6}) {
    OutputInstants in;
    const int count = static_cast<int>((e.size() - 200) / stride);
    in.tick.resize(count);
    in.frac = Eigen::VectorXd::Zero(count);
    in.y.resize(count);
    for (int j = 0; j < count; ++j) {
      in.tick(j) = 100 + stride * j;
      in.y(j) = y(in.tick(j)) + 2.0;
    }
    LeastSquaresOptions o;
    o.lags = 79;
    const MarkovFit fit = instrumental_variable_markov(u, e, in, o);
    EXPECT_LT((fit.h - g).cwiseAbs().maxCoeff(), 1e-10) << stride;
    // Always reported (the refined single-precision solve used to skip it).
    EXPECT_STREQ(fit.solver, "lu");
    EXPECT_GT(fit.condition, 1.0);
    EXPECT_LT(fit.condition, 1e3);
    EXPECT_NEAR(fit.offset, 2.0, 1e-10);
    // The structured (uniform-stride) normal equations agree with plain least squares here.
    const MarkovFit ls = least_squares_markov(u, in, o);
    EXPECT_LT((ls.h - g).cwiseAbs().maxCoeff(), 1e-10) << stride;
  }
}

// Issue 14: the Gram (normal-equations) path only where its condition makes it as accurate as
// QR; a strongly coloured input (kappa(Phi)^2 beyond 1e8) goes to QR, and both report kappa.
TEST(LeastSquaresMarkov, ConditionDecidesBetweenNormalEquationsAndQr) {
  const int lags = 40;
  Eigen::VectorXd h(lags + 1);
  for (int l = 0; l <= lags; ++l) h(l) = l == 0 ? 0.0 : std::exp(-0.1 * l) * std::sin(0.3 * l);
  auto fit_on = [&](const Eigen::VectorXd& x) {
    OutputInstants in;
    const int count = static_cast<int>(x.size()) - lags - 1;
    in.tick = Eigen::VectorXi::LinSpaced(count, lags + 1, lags + count);
    in.frac = Eigen::VectorXd::Zero(count);
    in.y.resize(count);
    for (int j = 0; j < count; ++j)
      in.y(j) = h.dot(x.segment(in.tick(j) - lags, lags + 1).reverse()) + 1.5;
    LeastSquaresOptions o;
    o.lags = lags;
    const MarkovFit fit = least_squares_markov(x, in, o);
    EXPECT_LT((fit.h - h).cwiseAbs().maxCoeff(), 1e-8 * h.cwiseAbs().maxCoeff()) << fit.solver;
    EXPECT_NEAR(fit.offset, 1.5, 1e-7) << fit.solver;
    return fit;
  };
  const MarkovFit white = fit_on(inverse_prbs({11, 1.0, 1, 1}));
  EXPECT_STREQ(white.solver, "normal-equations");
  EXPECT_GT(white.condition, 1.0);
  EXPECT_LT(white.condition, 3.0);  // inverse PRBS regressors: nearly orthogonal
  // Twice low-passed noise (poles 0.995): neighbouring lags almost collinear.
  PortableRandom rng(3);
  Eigen::VectorXd coloured(4000);
  double s1 = 0.0, s2 = 0.0;
  for (Eigen::Index k = 0; k < coloured.size(); ++k) {
    s1 = 0.995 * s1 + rng.normal();
    s2 = 0.995 * s2 + s1;
    coloured(k) = s2;
  }
  const MarkovFit qr = fit_on(coloured);
  EXPECT_STREQ(qr.solver, "qr");
  EXPECT_GT(qr.condition, 1e3);  // (QR's |R_11| / |R_nn|: a lower bound, the Gram rcond chose)
  EXPECT_LT(qr.condition, kMarkovMaxCondition);
}

TEST(LeastSquaresMarkov, RejectsUnexcitedAndShortData) {
  OutputInstants in =
      place_on_grid(Eigen::VectorXd::LinSpaced(100, 0.0, 0.99), Eigen::VectorXd::Ones(100), 0.01);
  LeastSquaresOptions o;
  o.lags = 20;
  EXPECT_THROW(least_squares_markov(Eigen::VectorXd::Zero(100), in, o), DataError);
  o.lags = 120;
  EXPECT_THROW(least_squares_markov(Eigen::VectorXd::Random(100), in, o), DataError);
}

TEST(PlaceOnGrid, SplitsTimesIntoTickAndFraction) {
  Eigen::VectorXd t(3), y(3);
  t << 0.0, 1.0 / 30.0, 2.0 / 30.0;
  y << 1, 2, 3;
  const OutputInstants in = place_on_grid(t, y, 0.005);
  EXPECT_EQ(in.tick(1), 6);
  EXPECT_NEAR(in.frac(1), 2.0 / 3.0, 1e-9);
  EXPECT_EQ(in.tick(2), 13);
  EXPECT_NEAR(in.frac(2), 1.0 / 3.0, 1e-9);
  int stride = 0;
  EXPECT_FALSE(uniform_on_grid(in, &stride));
  const OutputInstants grid =
      place_on_grid(Eigen::VectorXd::LinSpaced(5, 0.0, 0.08), y.head(1).replicate(5, 1), 0.005);
  EXPECT_TRUE(uniform_on_grid(grid, &stride));
  EXPECT_EQ(stride, 4);
}

}  // namespace
}  // namespace vvt::ident
