#pragma once
// Poles, zeros, gains and frequency response of state-space systems.

#include <complex>
#include <vector>

#include <Eigen/Dense>

#include "vvt/lti/state_space.hpp"

namespace vvt::lti {

Eigen::VectorXcd poles(const StateSpace& sys);

// Invariant (transmission) zeros of a square system, finite zeros only. MIMO: generalized
// eigenvalues of the Rosenbrock pencil [[A, B], [C, D]] - z [[I, 0], [0, 0]]. SISO: eig(A - B C /
// D) if D != 0, else orthogonal deflation of the relative degree (no infinite eigenvalues
// computed).
Eigen::VectorXcd zeros(const StateSpace& sys);

// Continuous: -C A^-1 B + D; discrete: C (I - A)^-1 B + D. Throws NumericalError if the system has
// a pole at s = 0 / z = 1 (integrator), saying so.
Eigen::MatrixXd dc_gain(const StateSpace& sys);

// Asymptotic stability: Re(p) < 0 (continuous) or |p| < 1 (discrete) for every pole.
bool is_stable(const StateSpace& sys);

// The quantity whose sign or size decides stability, not a margin: the spectral radius max |p|
// (discrete; stable iff < 1) or the spectral abscissa max Re(p) (continuous; stable iff < 0).
double spectral_bound(const StateSpace& sys);

// G(jw) for continuous systems, G(e^{jwT}) for discrete ones; omega in rad/s.
Eigen::MatrixXcd frequency_response(const StateSpace& sys, double omega_rad_s);
std::complex<double> frequency_response_siso(const StateSpace& sys, double omega_rad_s);

// Logarithmically spaced frequencies (rad/s) between f_lo_hz and f_hi_hz, inclusive.
std::vector<double> log_frequencies_rad(double f_lo_hz, double f_hi_hz, int count);

}  // namespace vvt::lti
