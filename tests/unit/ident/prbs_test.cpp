// algorithms.md §8 items 1–2: m-sequence periods and the inverse PRBS properties, exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "vvt/error.hpp"
#include "vvt/ident/prbs.hpp"

namespace vvt::ident {
namespace {

// Period of the LFSR state sequence, counted by running the register until the seed returns.
long lfsr_period(int order, const std::vector<int>& taps) {
  std::vector<int> state(static_cast<size_t>(order), 1);
  const std::vector<int> seed = state;
  for (long k = 1; k <= (1L << order); ++k) {
    int bit = 0;
    for (int t : taps) bit ^= state[static_cast<size_t>(t - 1)];
    state.insert(state.begin(), bit);
    state.pop_back();
    if (state == seed) return k;
  }
  return -1;
}

TEST(Prbs, EveryTapsRowHasFullPeriod) {
  const std::vector<std::pair<int, std::vector<int>>> rows = {
      {6, {5, 6}},           {6, {1, 6}},          {7, {4, 7}},           {7, {6, 7}},
      {7, {3, 7}},           {8, {2, 3, 4, 8}},    {8, {4, 5, 6, 8}},     {8, {1, 2, 7, 8}},
      {9, {5, 9}},           {9, {4, 9}},          {10, {7, 10}},         {10, {3, 10}},
      {11, {9, 11}},         {11, {2, 11}},        {12, {6, 8, 11, 12}},  {12, {1, 4, 6, 12}},
      {12, {4, 10, 11, 12}}, {12, {3, 4, 7, 12}},  {13, {9, 10, 12, 13}}, {13, {1, 3, 4, 13}},
      {13, {8, 11, 12, 13}}, {13, {1, 2, 12, 13}}, {14, {4, 8, 13, 14}},  {15, {14, 15}},
      {16, {4, 13, 15, 16}}};
  for (const auto& [order, taps] : rows) {
    EXPECT_EQ(lfsr_period(order, taps), (1L << order) - 1) << "order " << order;
  }
  for (int order = 6; order <= 16; ++order) {
    EXPECT_EQ(lfsr_period(order, default_prbs_taps(order)), (1L << order) - 1);
  }
}

TEST(Prbs, MSequenceBalanceAndAutocorrelation) {
  for (int order = 6; order <= 12; ++order) {
    const Eigen::VectorXd s = m_sequence(order, 2.0);
    const long m = (1L << order) - 1;
    ASSERT_EQ(s.size(), m);
    EXPECT_EQ((s.array() > 0).count(), 1L << (order - 1));
    EXPECT_DOUBLE_EQ(s.sum(), 2.0);
    const Eigen::VectorXd r = periodic_autocorrelation(s);
    EXPECT_NEAR(r(0), 4.0, 1e-12);
    for (long tau = 1; tau < m; ++tau) EXPECT_NEAR(r(tau), -4.0 / m, 1e-12);
  }
}

TEST(Prbs, ReciprocalTapsGiveTheTimeReversedSequence) {
  const Eigen::VectorXd a = m_sequence(13, 1.0, {9, 10, 12, 13});
  const Eigen::VectorXd b = m_sequence(13, 1.0, {1, 3, 4, 13});
  const long m = a.size();
  // Some shift of b reversed equals a.
  bool found = false;
  for (long shift = 0; shift < m && !found; ++shift) {
    bool same = true;
    for (long k = 0; k < m && same; ++k) same = a(k) == b((shift - k + m) % m);
    found = same;
  }
  EXPECT_TRUE(found);
}

TEST(InversePrbs, AntiPeriodicZeroMeanAndExactAutocorrelation) {
  for (int order : {6, 7, 9, 11}) {
    const PrbsSpec spec{order, 12.0, 1, 1};
    const Eigen::VectorXd u = inverse_prbs(spec);
    const long m = prbs_length(order);
    ASSERT_EQ(u.size(), 2 * m);
    for (long k = 0; k < m; ++k) EXPECT_EQ(u(k + m), -u(k));
    EXPECT_EQ(u.sum(), 0.0);
    const Eigen::VectorXd r = periodic_autocorrelation(u);
    const double a2 = 144.0;
    EXPECT_NEAR(r(0), a2, 1e-12);
    EXPECT_NEAR(r(m), -a2, 1e-12);
    for (long tau = 1; tau < m; ++tau) {
      const double expected = (tau % 2 == 1 ? a2 : -a2) / static_cast<double>(m);
      EXPECT_NEAR(r(tau), expected, 1e-12) << "tau " << tau;
    }
    for (long tau = 0; tau < 2 * m; ++tau) {
      EXPECT_NEAR(inverse_prbs_autocorrelation(spec, tau), r(tau), 1e-12) << tau;
    }
    EXPECT_NEAR(inverse_prbs_autocorrelation(spec, -3), r(2 * m - 3), 1e-12);
  }
}

TEST(InversePrbs, HeldDigitsAutocorrelationIsExact) {
  const PrbsSpec spec{7, 1.5, 3, 2};
  const Eigen::VectorXd u = inverse_prbs(spec);
  const long period = 2 * 127 * 3;
  ASSERT_EQ(u.size(), 2 * period);
  const Eigen::VectorXd r = periodic_autocorrelation(u.head(period));
  for (long tau = 0; tau < period; ++tau) {
    EXPECT_NEAR(inverse_prbs_autocorrelation(spec, tau), r(tau), 1e-12) << tau;
  }
  for (long k = 0; k < period; ++k) EXPECT_EQ(u(k + period), u(k));
}

TEST(InversePrbs, OnlyOddHarmonics) {
  const PrbsSpec spec{7, 1.0, 1, 1};
  const Eigen::VectorXd u = inverse_prbs(spec);
  const long n = u.size(), m = n / 2;
  for (long bin = 0; bin < n; ++bin) {
    std::complex<double> sum = 0.0;
    for (long k = 0; k < n; ++k) {
      sum += u(k) * std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(bin * k) / n);
    }
    const double power = std::norm(sum);
    if (bin % 2 == 0) {
      EXPECT_NEAR(power, 0.0, 1e-12) << bin;
    } else if (bin == m) {
      EXPECT_NEAR(power, 4.0, 1e-9);
    } else {
      EXPECT_NEAR(power, 4.0 * (m + 1), 1e-8) << bin;
    }
  }
}

TEST(InversePrbs, LengthsOfThePaperExperiment) {
  EXPECT_EQ(inverse_prbs({13, 12.0, 1, 1}).size(), 16382);  // 81.91 s at 5 ms
  EXPECT_EQ(inverse_prbs({11, 12.0, 1, 1}).size(), 4094);
  EXPECT_EQ(inverse_prbs({11, 12.0, 4, 1}).size(), 16376);  // 81.88 s: nb 11 clocked at 20 ms
}

TEST(InversePrbs, RejectsBadSpecs) {
  EXPECT_THROW(default_prbs_taps(5), InvalidArgument);
  EXPECT_THROW(inverse_prbs({13, 0.0, 1, 1}), InvalidArgument);
  EXPECT_THROW(inverse_prbs({13, 1.0, 0, 1}), InvalidArgument);
  EXPECT_THROW(inverse_prbs({13, 1.0, 1, 0}), InvalidArgument);
  EXPECT_THROW(m_sequence(7, 1.0, {3, 6}), InvalidArgument);
}

// Issue 14: the orders accepted are exactly those with taps, and each gives its full period.
TEST(InversePrbs, SupportedOrdersAreExactlyThoseWithTaps) {
  for (int order = 2; order <= 30; ++order) {
    if (prbs_order_supported(order)) {
      EXPECT_EQ(inverse_prbs({order, 1.0, 1, 1}).size(), 2 * prbs_length(order)) << order;
    } else {
      EXPECT_THROW(default_prbs_taps(order), InvalidArgument) << order;
      EXPECT_THROW(inverse_prbs({order, 1.0, 1, 1}), InvalidArgument) << order;
    }
  }
  EXPECT_EQ(kMinPrbsOrder, 6);
  EXPECT_EQ(kMaxPrbsOrder, 16);
}

// Custom taps whose polynomial is not primitive repeat early: refused, with the period found.
TEST(MSequence, CustomTapsMustRunTheFullPeriod) {
  // x^4 + x^2 + 1 = (x^2 + x + 1)^2: period 6, not 15.
  EXPECT_EQ(lfsr_period(4, {2, 4}), 6);
  try {
    m_sequence(4, 1.0, {2, 4});
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("repeats after 6 steps"), std::string::npos) << e.what();
  }
  // x^8 + x^4 + 1 is not primitive either.
  EXPECT_LT(lfsr_period(8, {4, 8}), 255);
  EXPECT_THROW(m_sequence(8, 1.0, {4, 8}), InvalidArgument);
  // Primitive custom taps (the table's alternatives, and x^4 + x^3 + 1) pass.
  EXPECT_EQ(m_sequence(4, 1.0, {3, 4}).size(), 15);
  EXPECT_EQ(m_sequence(13, 1.0, {1, 3, 4, 13}).size(), 8191);
  EXPECT_EQ(m_sequence(18, 1.0, {11, 18}).size(), (1 << 18) - 1);  // beyond the default table
}

}  // namespace
}  // namespace vvt::ident
