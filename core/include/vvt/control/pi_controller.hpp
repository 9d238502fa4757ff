#pragma once
// The PI baseline C(s) = kp + ki / s of the paper (Eq. 26: kp = 0.2, ki = 0.1), as a Controller in
// error form: continuous, plus Tustin at the bench period. The bench's fall-back controller and
// the baseline of every comparison.

#include "vvt/control/controller.hpp"

namespace vvt::control {

// Throws InvalidArgument for non-finite gains or bad limits.
Controller pi_controller(double kp, double ki, double bench_ts = 0.005, const Limits& limits = {});

}  // namespace vvt::control
