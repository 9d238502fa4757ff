#pragma once
// The part of the measured output the PRBS does not explain (algorithms.md §2.3, "data-based R_i").
//
// On the bench the residual y - (PRBS response) is dominated by the cam-torque ripple at the engine
// cycle frequency. The paper's identified 4th-order models carry that mode because their output
// covariances came from the data, not from the Markov parameters alone. With multirate data the
// residual is only seen at the slow instants, so its fast-lag covariances are modelled: the
// highest peak of the residual's periodogram between DC and the slow Nyquist frequency, if it
// stands out of the noise, is a resonance with that frequency, the variance of a line of that
// power (amplitude A: A^2 / 2) and a damping from the peak's half-power width, at least 0.02 (a
// periodic disturbance is a line, not a decaying mode; the floor keeps the model stable). Below
// the slow Nyquist frequency its continuous equivalent is unambiguous and is sampled at the fast
// period: z_f = rho_f e^{j theta_f}. It enters the q-Markov data matrix as O X O' of the randomly
// phased damped oscillator A = rho_f Rot(theta_f), C = [1 0], X = variance * I:
//   D(i, j) = variance rho_f^(i+j) cos(theta_f (i - j)),
// rank 2, so the realization carries the poles z_f exactly.

#include <Eigen/Dense>

namespace vvt::ident {

struct ResidualResonanceOptions {
  // A line stands out when its periodogram peak exceeds this many times the mean level: the
  // largest of n/2 bins of white noise exceeds 25 x with probability about n e^-25 / 2.
  double line_significance = 25.0;
  // A periodic disturbance is a line, not a decaying mode; as a model of it the resonance gets at
  // least this damping (keeps the realized model strictly stable).
  double min_damping = 0.02;
};

struct ResidualResonance {
  bool found = false;         // false: no line stands out of the residual (peak below significance)
  double frequency_hz = 0.0;  // of the continuous equivalent
  double damping = 0.0;       // zeta of the continuous equivalent
  double variance = 0.0;      // of the resonance (deg^2); the whole residual's if !found
  double fast_radius = 0.0;   // rho_f
  double fast_angle = 0.0;    // theta_f (rad per fast tick)
};

// residual: the slow-rate residual samples, spaced slow_period_s apart on average; fast_period_s:
// the input period T. InvalidArgument for periods that are not positive, fewer than 32 samples or
// options out of range (significance > 1, damping in (0, 0.5]).
ResidualResonance fit_residual_resonance(const Eigen::VectorXd& residual, double slow_period_s,
                                         double fast_period_s,
                                         const ResidualResonanceOptions& options = {});

// The q x q data-matrix term of the resonance (zero if !found).
Eigen::MatrixXd resonance_data_matrix(const ResidualResonance& resonance, int q);

}  // namespace vvt::ident
