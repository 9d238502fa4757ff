#include "vvt/ident/closed_loop_conversion.hpp"

#include <cmath>

#include "vvt/error.hpp"

namespace vvt::ident {

lti::StateSpace open_loop_from_closed_loop(const lti::StateSpace& h, double kp,
                                           bool strictly_proper) {
  lti::validate(h);
  if (!h.is_siso()) throw InvalidArgument("closed loop -> open loop: SISO systems only");
  if (!(std::abs(kp) > 0.0) || !std::isfinite(kp)) {
    throw InvalidArgument("closed loop -> open loop: the loop gain kp must be finite and nonzero");
  }
  const double dh = strictly_proper ? 0.0 : h.d(0, 0);
  if (!(std::abs(1.0 - dh) > 1e-12)) {
    throw NumericalError("closed loop -> open loop: 1 - D_h is singular (closed loop D = 1)");
  }
  const double delta = 1.0 / (1.0 - dh);
  lti::StateSpace g;
  g.ts = h.ts;
  g.a = h.a + h.b * delta * h.c;
  g.b = h.b * (delta / kp);
  g.c = delta * h.c;
  g.d = Eigen::MatrixXd::Constant(1, 1, dh * delta / kp);
  return g;
}

}  // namespace vvt::ident
