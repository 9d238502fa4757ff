// The residual resonance behind `covariance: data` (residual_resonance.hpp): a line in noise is
// found at its frequency and power, white noise has none, and its data-matrix term is the rank-2
// O X O' of the oscillator, so a realization from it carries exactly the fast poles.
#include "vvt/ident/residual_resonance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "vvt/error.hpp"
#include "vvt/ident/identify.hpp"
#include "vvt/ident/synthetic_experiment.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::ident {
namespace {

Eigen::VectorXd line_in_noise(Eigen::Index n, double slow_period, double hz, double amplitude,
                              double noise_std, std::uint64_t seed) {
  PortableRandom rng(seed);
  Eigen::VectorXd e(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double t = static_cast<double>(j) * slow_period;
    e(j) = amplitude * std::cos(2.0 * std::numbers::pi * hz * t + 0.3) + noise_std * rng.normal();
  }
  return e;
}

TEST(ResidualResonance, FindsTheEngineCycleLineInNoise) {
  struct Line {
    double slow_period, hz;
  };
  // 1500 rpm (20 ms, 12.5 Hz) and 1000 rpm (30 ms, 8.33 Hz): 4 cam events per cycle, and a line
  // off the quarter of the sampling rate.
  for (const Line c : {Line{0.020, 12.5}, Line{0.030, 1000.0 / 120.0}, Line{0.020, 7.3}}) {
    const Eigen::VectorXd e = line_in_noise(4000, c.slow_period, c.hz, 0.7, 0.5, 11);
    const ResidualResonance r = fit_residual_resonance(e, c.slow_period, 0.005);
    ASSERT_TRUE(r.found) << c.hz;
    EXPECT_NEAR(r.frequency_hz, c.hz, 0.002 * c.hz);
    EXPECT_NEAR(r.variance, 0.7 * 0.7 / 2.0, 0.1 * 0.245);
    EXPECT_GE(r.damping, 0.02);
    // The fast pole is the continuous resonance sampled at 5 ms.
    EXPECT_NEAR(r.fast_angle, 2.0 * std::numbers::pi * r.frequency_hz * 0.005, 1e-12);
    const double wn =
        2.0 * std::numbers::pi * r.frequency_hz / std::sqrt(1 - r.damping * r.damping);
    EXPECT_NEAR(r.fast_radius, std::exp(-r.damping * wn * 0.005), 1e-12);
  }
}

TEST(ResidualResonance, WhiteNoiseHasNoLine) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Eigen::VectorXd e = line_in_noise(4000, 0.02, 12.5, 0.0, 1.0, seed);
    const ResidualResonance r = fit_residual_resonance(e, 0.02, 0.005);
    EXPECT_FALSE(r.found) << seed;
    EXPECT_NEAR(r.variance, 1.0, 0.1);
    EXPECT_TRUE(resonance_data_matrix(r, 10).isZero(0.0));
  }
}

TEST(ResidualResonance, DataMatrixTermIsTheOscillatorsRankTwoCovariance) {
  ResidualResonance r;
  r.found = true;
  r.variance = 0.25;
  r.fast_radius = 0.995;
  r.fast_angle = 2.0 * std::numbers::pi * 12.5 * 0.005;
  const int q = 40;
  const Eigen::MatrixXd d = resonance_data_matrix(r, q);
  EXPECT_NEAR(d(0, 0), 0.25, 1e-15);
  EXPECT_NEAR(d(3, 1), 0.25 * std::pow(0.995, 4) * std::cos(2 * r.fast_angle), 1e-15);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(d);
  const Eigen::VectorXd lambda = eig.eigenvalues().reverse();
  EXPECT_GT(lambda(1), 0.0);
  EXPECT_LT(lambda.tail(q - 2).cwiseAbs().maxCoeff(), 1e-13 * lambda(0));
  // Shift invariance of the range: A = P_{q-1}^+ Pbar_{q-1} has the poles rho e^{+-j theta}.
  const Eigen::MatrixXd p = eig.eigenvectors().rightCols(2);
  const Eigen::MatrixXd a =
      p.topRows(q - 1).completeOrthogonalDecomposition().solve(p.bottomRows(q - 1));
  const Eigen::VectorXcd poles = a.eigenvalues();
  const std::complex<double> expected = std::polar(r.fast_radius, r.fast_angle);
  for (Eigen::Index i = 0; i < 2; ++i) {
    const std::complex<double> z = poles(i).imag() > 0 ? poles(i) : std::conj(poles(i));
    EXPECT_LT(std::abs(z - expected), 1e-10);
  }
}

TEST(ResidualResonance, RejectsBadInput) {
  const Eigen::VectorXd e = line_in_noise(100, 0.02, 12.5, 0.7, 0.5, 1);
  EXPECT_THROW(fit_residual_resonance(e, 0.0, 0.005), InvalidArgument);
  EXPECT_THROW(fit_residual_resonance(e, 0.02, -1.0), InvalidArgument);
  EXPECT_THROW(fit_residual_resonance(e.head(20), 0.02, 0.005), InvalidArgument);
  EXPECT_THROW(resonance_data_matrix(ResidualResonance{}, 0), InvalidArgument);
}

// Without a periodic disturbance the data covariance changes nothing that matters: the
// second-order model from `data` has the same poles as from `markov`.
TEST(ResidualResonance, IdentifyWithDataCovarianceOnANoiseOnlyLoop) {
  const lti::TransferFunction plant{Eigen::Vector3d(0.0003, -0.06, 647.2),
                                    Eigen::Vector3d(1.0, 7.615, 20.67), 0.0};
  SyntheticExperimentOptions so;
  so.noise_std_deg = 0.2;
  so.quantization_deg = 1.0;
  so.seed = 5;
  const SyntheticExperiment ex = simulate_prbs_experiment(plant, so);
  IdentifyOptions o;
  o.order = 2;
  o.refine = IdentifyRefinement::none;  // the covers compared (a data model is not refined)
  const IdentificationResult markov = identify(ex.record, o);
  o.covariance = IdentifyCovariance::data;
  const IdentificationResult data = identify(ex.record, o);
  EXPECT_EQ(markov.covariance, IdentifyCovariance::markov);
  EXPECT_EQ(data.covariance, IdentifyCovariance::data);
  EXPECT_FALSE(data.residual_resonance.found);
  const Eigen::VectorXcd pm = markov.open_loop_continuous.a.eigenvalues();
  const Eigen::VectorXcd pd = data.open_loop_continuous.a.eigenvalues();
  for (Eigen::Index i = 0; i < 2; ++i) {
    double nearest = 1e300;
    for (Eigen::Index k = 0; k < 2; ++k) nearest = std::min(nearest, std::abs(pm(i) - pd(k)));
    EXPECT_LT(nearest, 1e-6 * std::abs(pm(i)));
  }
  EXPECT_EQ(identify_covariance_from_string("data"), IdentifyCovariance::data);
  EXPECT_THROW(identify_covariance_from_string("both"), InvalidArgument);
}

}  // namespace
}  // namespace vvt::ident
