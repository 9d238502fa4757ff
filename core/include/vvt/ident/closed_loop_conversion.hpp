#pragma once
// Indirect closed loop -> open loop (algorithms.md §4.1), in state space.

#include "vvt/lti/state_space.hpp"

namespace vvt::ident {

// For u = kp (r - y): H = (1 + G kp)^-1 G kp  =>  G = H (1 - H)^-1 / kp, realised as
//   A_g = A_h + B_h D C_h,  B_g = B_h D / kp,  C_g = D C_h,  D_g = D_h D / kp,  D = (1 - D_h)^-1.
// strictly_proper forces D_h = 0 first (the estimated h_0 of a strictly proper plant is noise).
// InvalidArgument for a non-SISO H or kp = 0; NumericalError if 1 - D_h is singular.
lti::StateSpace open_loop_from_closed_loop(const lti::StateSpace& h, double kp,
                                           bool strictly_proper = true);

}  // namespace vvt::ident
