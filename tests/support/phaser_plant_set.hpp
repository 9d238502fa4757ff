#pragma once
// The seeded plant set of issue 14's accuracy target: continuous 2nd-order plants with DC gain
// 20-60 deg/V, poles real or complex with real parts in [-20, -1] rad/s, with or without a real
// zero, each identified from one inverse-PRBS-13 period (1 deg quantisation, 0.3 deg noise) in the
// bench loop at a rate ratio 2-8. Used by tests/unit/ident/output_error_refinement_test.cpp and
// tests/bench/identify_accuracy.cpp, so both score the same plants.
//
// Draws (vvt::PortableRandom, seed per plant): DC gain uniform in [20, 60]; even index: a real
// pair, both log-uniform in [1, 20] rad/s; odd: a complex pair, real part log-uniform in [1, 20],
// imaginary part uniform in [0.3, 2] x the real part; every second pair of indices has a zero,
// |z| log-uniform in [2, 40] rad/s, in the right half plane one time in three (a phaser's
// non-minimum-phase oil path). A draw whose sampled bench loop (kp = 0.1 on the held measurement)
// is unstable at any ratio 2-8 cannot be experimented on and is drawn again.

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "vvt/ident/output_error_refinement.hpp"
#include "vvt/ident/synthetic_experiment.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/lti/transfer_function.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::test {

struct RangePlant {
  lti::TransferFunction tf;
  std::string label;
};

inline double log_uniform(PortableRandom& g, double lo, double hi) {
  return lo * std::pow(hi / lo, g.uniform());
}

// Spectral radius of the lifted on-grid loop over one measurement period of `ratio` ticks:
// x+ = (A^N - sum_i A^i B kp C) x, the command held on the measurement.
inline double lifted_loop_radius(const lti::StateSpace& plant, double kp, int ratio, double ts) {
  const lti::StateSpace d = lti::c2d(plant, ts);
  Eigen::MatrixXd power = Eigen::MatrixXd::Identity(d.a.rows(), d.a.cols());
  Eigen::MatrixXd gamma = Eigen::MatrixXd::Zero(d.a.rows(), 1);
  for (int i = 0; i < ratio; ++i) {
    gamma += power * d.b;
    power = d.a * power;
  }
  const Eigen::MatrixXd m = power - kp * gamma * d.c;
  return Eigen::EigenSolver<Eigen::MatrixXd>(m, false).eigenvalues().cwiseAbs().maxCoeff();
}

inline RangePlant range_plant(int index) {
  PortableRandom g(0x14a11ULL + 7919ULL * static_cast<std::uint64_t>(index));
  for (;;) {
    const double gain = g.uniform(20.0, 60.0);
    Eigen::Vector3d den;
    char poles[96];
    if (index % 2 == 0) {
      const double p1 = log_uniform(g, 1.0, 20.0), p2 = log_uniform(g, 1.0, 20.0);
      den << 1.0, p1 + p2, p1 * p2;
      std::snprintf(poles, sizeof poles, "poles -%.2f, -%.2f", p1, p2);
    } else {
      const double s = log_uniform(g, 1.0, 20.0), w = g.uniform(0.3, 2.0) * s;
      den << 1.0, 2.0 * s, s * s + w * w;
      std::snprintf(poles, sizeof poles, "poles -%.2f +- %.2fj", s, w);
    }
    Eigen::VectorXd num(2);
    std::string zero = "no zero";
    if ((index / 2) % 2 == 1) {
      const double z = log_uniform(g, 2.0, 40.0) * (g.uniform() < 1.0 / 3.0 ? 1.0 : -1.0);
      // gain a0 (1 - s / z): the zero at s = z, DC gain `gain`.
      num << -gain * den(2) / z, gain * den(2);
      char buf[48];
      std::snprintf(buf, sizeof buf, "zero %+.2f", z);
      zero = buf;
    } else {
      num << 0.0, gain * den(2);
    }
    RangePlant p{lti::TransferFunction{num, den, 0.0}, ""};
    const lti::StateSpace ss = lti::to_state_space(p.tf);
    double worst = 0.0;
    for (int n = 2; n <= 8; ++n) worst = std::max(worst, lifted_loop_radius(ss, 0.1, n, 0.005));
    if (!(worst < 0.99)) continue;
    char label[200];
    std::snprintf(label, sizeof label, "#%d K %.1f, %s, %s", index, gain, poles, zero.c_str());
    p.label = label;
    return p;
  }
}

// The set's size and each cell's noise seed (plant i at rate ratio N).
inline constexpr int kRangePlants = 21;
inline std::uint64_t range_seed(int index, int ratio) {
  return 1000u + static_cast<std::uint64_t>(index * 10 + ratio);
}

// One inverse-PRBS-13 period (+-12 deg about 14 deg), measured every `ratio` ticks.
inline ident::SyntheticExperimentOptions range_experiment(int ratio, std::uint64_t seed) {
  ident::SyntheticExperimentOptions o;
  o.output_every_ticks = ratio;
  o.prbs = {13, 12.0, 1, 1};
  o.quantization_deg = 1.0;
  o.noise_std_deg = 0.3;
  o.seed = seed;
  return o;
}

// max over 40 log-spaced frequencies in 0.1-5 Hz of |G^ - G| / |G|.
inline double max_relative_error_band(const lti::StateSpace& model, const lti::StateSpace& plant) {
  double worst = 0.0;
  for (double w : lti::log_frequencies_rad(0.1, 5.0, 40)) {
    const std::complex<double> g = lti::frequency_response_siso(plant, w);
    worst = std::max(worst, std::abs(lti::frequency_response_siso(model, w) - g) / std::abs(g));
  }
  return worst;
}

// How many of a band's frequencies hold the true plant's magnitude and phase.
struct BandCoverage {
  int points = 0, magnitude_inside = 0, phase_inside = 0;
};
inline BandCoverage band_coverage(const ident::FrequencyBand& band, const lti::StateSpace& plant) {
  BandCoverage c;
  for (std::size_t k = 0; k < band.f_hz.size(); ++k) {
    const std::complex<double> g =
        lti::frequency_response_siso(plant, 2.0 * std::numbers::pi * band.f_hz[k]);
    const double mag = std::abs(g);
    // The true phase on the band's branch: the wrapped difference from the model's.
    double d = std::arg(g) * 180.0 / std::numbers::pi - band.phase_deg[k];
    d -= 360.0 * std::round(d / 360.0);
    const double phase = band.phase_deg[k] + d;
    ++c.points;
    if (mag >= band.mag_lo[k] && mag <= band.mag_hi[k]) ++c.magnitude_inside;
    if (phase >= band.phase_lo_deg[k] && phase <= band.phase_hi_deg[k]) ++c.phase_inside;
  }
  return c;
}

}  // namespace vvt::test
