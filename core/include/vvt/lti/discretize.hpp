#pragma once
// Continuous <-> discrete conversions.

#include "vvt/lti/state_space.hpp"

namespace vvt::lti {

enum class Discretization { zoh, tustin };

// c2d. For tustin, prewarp_rad_s > 0 matches the response at that frequency.
StateSpace c2d(const StateSpace& continuous_sys, double ts,
               Discretization method = Discretization::zoh, double prewarp_rad_s = 0.0);

// d2c. ZOH uses the principal matrix logarithm of [[A, B], [0, I]] and throws NumericalError if A
// has an eigenvalue on the closed negative real axis (no real ZOH equivalent: suggests Tustin or
// removing the mode). Tustin throws if A has an eigenvalue at -1.
StateSpace d2c(const StateSpace& discrete_sys, Discretization method = Discretization::zoh,
               double prewarp_rad_s = 0.0);

}  // namespace vvt::lti
