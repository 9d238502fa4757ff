#pragma once
// Bode magnitude and phase of a SISO system on a frequency grid, the phase unwrapped along the
// grid so that the curve is continuous (a third-order lag ends near -270 deg, not +90).

#include <vector>

#include <Eigen/Dense>

#include "vvt/lti/state_space.hpp"

namespace vvt::lti {

struct Bode {
  Eigen::VectorXd magnitude_db;  // 20 log10 |G(j w)|, floored at -6000 dB for an exact zero
  Eigen::VectorXd phase_deg;     // unwrapped from the first point, which lies in (-180, 180]
};

// omega in rad/s, increasing. Throws InvalidArgument for a non-SISO system.
Bode bode_siso(const StateSpace& sys, const std::vector<double>& omega_rad_s);

}  // namespace vvt::lti
