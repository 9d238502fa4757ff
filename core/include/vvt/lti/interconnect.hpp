#pragma once
// Interconnections. All operands must share the same domain and period.

#include "vvt/lti/state_space.hpp"

namespace vvt::lti {

// y = second(first(u)).
StateSpace series(const StateSpace& first, const StateSpace& second);

// Sum of two systems with the same input and output sizes: y = g1(u) + g2(u).
StateSpace parallel(const StateSpace& g1, const StateSpace& g2);

// Closed loop of plant g with controller k in the feedback path:
//   u = r + sign * k(y),  y = g(u);   result maps r -> y.   sign = -1 is negative feedback.
// Throws NumericalError if the loop is not well posed (I - sign*Dg*Dk singular).
StateSpace feedback(const StateSpace& g, const StateSpace& k, int sign = -1);

// Unity-feedback loop r -> y with the controller in the forward path: u = k(r - y), y = g(u).
StateSpace unity_feedback_loop(const StateSpace& k, const StateSpace& g);

}  // namespace vvt::lti
