#include "vvt/control/pi_controller.hpp"

#include <cmath>

#include "vvt/error.hpp"

namespace vvt::control {

using Eigen::MatrixXd;

Controller pi_controller(double kp, double ki, double bench_ts, const Limits& limits) {
  if (!std::isfinite(kp) || !std::isfinite(ki)) throw InvalidArgument("PI gains must be finite");
  validate(limits);
  Controller c;
  c.kind = ControllerKind::pi;
  c.limits = limits;
  c.design.variant = "pi";
  c.design.verdict = DesignVerdict::given;
  if (ki != 0.0) {
    c.continuous = lti::StateSpace{MatrixXd::Zero(1, 1), MatrixXd::Ones(1, 1),
                                   MatrixXd::Constant(1, 1, ki), MatrixXd::Constant(1, 1, kp), 0.0};
  } else {
    c.continuous = lti::static_gain(MatrixXd::Constant(1, 1, kp));
  }
  c.discrete = controller_at_period(*c.continuous, bench_ts);
  return c;
}

}  // namespace vvt::control
