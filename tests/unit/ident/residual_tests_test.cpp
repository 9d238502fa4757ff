// Residual whiteness and cross-correlation tests (resid-style) of identified models.
#include <gtest/gtest.h>

#include <cmath>

#include "vvt/error.hpp"
#include "vvt/ident/residual_tests.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::ident {
namespace residual_tests_unit {

TEST(ResidualTests, NormalAndChiSquareQuantiles) {
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-12);
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-8);
  EXPECT_NEAR(normal_quantile(0.995), 2.575829303548901, 1e-8);
  EXPECT_NEAR(normal_quantile(0.01), -2.326347874040841, 1e-8);
  EXPECT_NEAR(normal_quantile(1e-6), -4.753424308822899, 1e-7);
  EXPECT_THROW(normal_quantile(0.0), InvalidArgument);
  EXPECT_THROW(normal_quantile(1.0), InvalidArgument);
  // Tabulated chi-square quantiles (Wilson-Hilferty is within 0.2 % here).
  EXPECT_NEAR(chi_square_quantile(0.95, 20), 31.4104, 0.03);
  EXPECT_NEAR(chi_square_quantile(0.99, 20), 37.5662, 0.04);
  EXPECT_NEAR(chi_square_quantile(0.99, 10), 23.2093, 0.05);
}

Eigen::VectorXd white(int n, std::uint64_t seed) {
  PortableRandom rng(seed);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = rng.normal();
  return v;
}

TEST(ResidualTests, WhitenessPassesWhiteNoiseAndFailsColouredNoise) {
  const Eigen::VectorXd e = white(4000, 3);
  const ResidualTest t = residual_whiteness_test(e, 20, 0.99);
  EXPECT_TRUE(t.passed) << t.statistic << " > " << t.threshold;
  EXPECT_EQ(t.lags, 20);
  EXPECT_NEAR(t.correlation_band, 2.5758 / std::sqrt(4000.0), 1e-4);
  EXPECT_LT(t.max_abs_correlation, 1.5 * t.correlation_band);  // 20 lags: one may touch the band
  Eigen::VectorXd ar = e;
  for (Eigen::Index i = 1; i < ar.size(); ++i) ar(i) += 0.3 * ar(i - 1);
  const ResidualTest c = residual_whiteness_test(ar, 20, 0.99);
  EXPECT_FALSE(c.passed);
  EXPECT_NEAR(c.max_abs_correlation, 0.3, 0.05);
  EXPECT_THROW(residual_whiteness_test(e, 20, 1.0), InvalidArgument);
  EXPECT_THROW(residual_whiteness_test(e.head(30), 20, 0.99), InvalidArgument);
}

TEST(ResidualTests, CrossCorrelationFindsAnUnmodelledInputEffect) {
  // Residual sampled every 4 ticks of a white input: independent noise passes, a residual that
  // still holds 0.1 x(k - 3) fails.
  const Eigen::VectorXd x = white(16000, 5);
  const Eigen::VectorXd noise = white(3900, 6);
  Eigen::VectorXi ticks(3900);
  Eigen::VectorXd leak(3900);
  for (int j = 0; j < 3900; ++j) {
    ticks(j) = 100 + 4 * j;
    leak(j) = noise(j) + 0.1 * x(ticks(j) - 3);
  }
  const ResidualTest ok = residual_cross_correlation_test(noise, ticks, x, 20, 0.99);
  EXPECT_TRUE(ok.passed) << ok.statistic << " > " << ok.threshold;
  EXPECT_EQ(ok.lags, 20);
  const ResidualTest bad = residual_cross_correlation_test(leak, ticks, x, 20, 0.99);
  EXPECT_FALSE(bad.passed);
  EXPECT_NEAR(bad.max_abs_correlation, 0.1, 0.03);
}

}  // namespace residual_tests_unit
}  // namespace vvt::ident
