// unresolved_modes on plants whose poles are written down: which are aliases above the
// measurement Nyquist frequency, which decay within a tick, and the alias frequencies in closed
// form (f - round(f / fs) fs).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "vvt/error.hpp"
#include "vvt/ident/identify.hpp"

namespace vvt::ident {
namespace {

constexpr double kPi = std::numbers::pi;

// A continuous plant with the given poles (pairs given by their upper pole), in modal form.
lti::StateSpace with_poles(const std::vector<std::complex<double>>& poles) {
  int n = 0;
  for (const auto& p : poles) n += p.imag() > 0.0 ? 2 : 1;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  int i = 0;
  for (const auto& p : poles) {
    if (p.imag() > 0.0) {
      a.block(i, i, 2, 2) << p.real(), p.imag(), -p.imag(), p.real();
      i += 2;
    } else {
      a(i, i) = p.real();
      i += 1;
    }
  }
  lti::StateSpace s;
  s.a = a;
  s.b = Eigen::MatrixXd::Ones(n, 1);
  s.c = Eigen::MatrixXd::Ones(1, n);
  s.d = Eigen::MatrixXd::Zero(1, 1);
  s.ts = 0.0;
  return s;
}

TEST(UnresolvedModes, ClassifiesPolesByTheControlAndMeasurementPeriods) {
  const double T = 0.005, tm = 0.02;  // 5 ms ticks, 50 Hz measurements: Nyquist 25 Hz
  const std::complex<double> slow(-2.0, 0.0), sub_tick(-3000.0, 0.0);
  const std::complex<double> aliased(-1.0, 2.0 * kPi * 60.0);    // zeta 0.0027 at 60 Hz
  const std::complex<double> damped(-60.0, 2.0 * kPi * 60.0);    // zeta 0.157
  const std::complex<double> below(-0.5, 2.0 * kPi * 20.0);      // 20 Hz < 25 Hz
  const std::complex<double> odd_alias(-0.2, 2.0 * kPi * 87.5);  // the 1500 rpm case
  const auto modes =
      unresolved_modes(with_poles({slow, sub_tick, aliased, damped, below, odd_alias}), T, tm);
  ASSERT_EQ(modes.size(), 3u);
  int seen_sub = 0, seen_alias = 0;
  for (const UnresolvedMode& m : modes) {
    if (m.kind == UnresolvedMode::Kind::sub_tick) {
      ++seen_sub;
      EXPECT_NEAR(m.real_rad_s, -3000.0, 1e-9);
      EXPECT_EQ(m.imag_rad_s, 0.0);
      EXPECT_NEAR(m.damping, 1.0, 1e-15);
      continue;
    }
    ++seen_alias;
    EXPECT_EQ(m.kind, UnresolvedMode::Kind::aliased);
    if (std::abs(m.frequency_hz - 60.0) < 1e-9) {
      EXPECT_NEAR(m.alias_hz, 10.0, 1e-9);  // 60 - 50
      EXPECT_NEAR(m.damping, 1.0 / std::abs(aliased), 1e-12);
    } else {
      EXPECT_NEAR(m.frequency_hz, 87.5, 1e-9);
      EXPECT_NEAR(m.alias_hz, 12.5, 1e-9);  // |87.5 - 100|: the engine cycle at 1500 rpm
    }
  }
  EXPECT_EQ(seen_sub, 1);
  EXPECT_EQ(seen_alias, 2);
}

TEST(UnresolvedModes, TheThresholdsAreWhereTheHeaderSaysTheyAre) {
  const double T = 0.005, tm = 0.02;
  // |p| T just below and just above kSubTickPoleDecay.
  EXPECT_TRUE(unresolved_modes(with_poles({{-0.99 * kSubTickPoleDecay / T, 0.0}}), T, tm).empty());
  EXPECT_EQ(unresolved_modes(with_poles({{-1.01 * kSubTickPoleDecay / T, 0.0}}), T, tm).size(), 1u);
  // A 40 Hz pair with damping just below and just above kAliasedModeDamping.
  const double w = 2.0 * kPi * 40.0;
  auto pair_with_damping = [&](double zeta) {
    const double wn = w / std::sqrt(1.0 - zeta * zeta);
    return std::complex<double>(-zeta * wn, w);
  };
  EXPECT_EQ(
      unresolved_modes(with_poles({pair_with_damping(0.99 * kAliasedModeDamping)}), T, tm).size(),
      1u);
  EXPECT_TRUE(
      unresolved_modes(with_poles({pair_with_damping(1.01 * kAliasedModeDamping)}), T, tm).empty());
  // The same light pair below the Nyquist frequency is resolved.
  EXPECT_TRUE(unresolved_modes(with_poles({{-0.1, 2.0 * kPi * 24.0}}), T, tm).empty());
}

TEST(UnresolvedModes, RefusesDiscretePlantsAndBadPeriods) {
  lti::StateSpace discrete = with_poles({{-2.0, 0.0}});
  EXPECT_THROW(unresolved_modes(discrete, 0.0, 0.02), InvalidArgument);
  EXPECT_THROW(unresolved_modes(discrete, 0.005, -1.0), InvalidArgument);
  discrete.ts = 0.005;
  EXPECT_THROW(unresolved_modes(discrete, 0.005, 0.02), InvalidArgument);
}

}  // namespace
}  // namespace vvt::ident
