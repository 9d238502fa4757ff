#pragma once
// The controller type shared by design, analysis, the simulator and the bench agent.
//
// Sign and units convention (design.md §3): the input is the tracking error e = r - y in deg, the
// output is the actuator command in V RELATIVE to the operating point u0; the absolute command is
// u0 + output, saturated to [limits.u_min, limits.u_max].

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "vvt/control/design_info.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::control {

enum class ControllerKind { pi, occ, occ_integrator, occ_dual_input, manual };

std::string_view to_string(ControllerKind kind);
// Throws InvalidArgument listing the valid names.
ControllerKind controller_kind_from_string(std::string_view name);

struct Limits {
  double u_min = 0.0;  // V
  double u_max = 5.0;  // V
};
// Throws InvalidArgument unless u_min < u_max, both finite.
void validate(const Limits& limits);

struct Controller {
  ControllerKind kind = ControllerKind::manual;
  // ts == 0; absent for a discrete design with no continuous equivalent (a manual discrete
  // controller, or design.continuous_absent_reason says why).
  std::optional<lti::StateSpace> continuous;
  lti::StateSpace discrete;  // ts == bench period (Tustin of `continuous` or a direct design)
  DesignInfo design;
  Limits limits;
};

// True if the (continuous or discrete) SISO controller has a pole at s = 0 / z = 1, i.e. integral
// action; such controllers need anti-windup.
bool has_integral_action(const lti::StateSpace& controller);

// Checks a controller: SISO, discrete part present with ts > 0, continuous part (if present)
// continuous, valid limits. Throws InvalidArgument naming the problem.
void validate(const Controller& controller);

// Continuous error-form controller -> Tustin at ts; a discrete one at another period goes through
// d2c/c2d Tustin; at the same period it is returned unchanged.
lti::StateSpace controller_at_period(const lti::StateSpace& controller, double ts);

}  // namespace vvt::control
