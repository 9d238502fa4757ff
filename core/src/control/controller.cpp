#include "vvt/control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "vvt/error.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/name_table.hpp"

namespace vvt::control {

namespace {
constexpr std::pair<ControllerKind, std::string_view> kKindNames[] = {
    {ControllerKind::pi, "pi"},
    {ControllerKind::occ, "occ"},
    {ControllerKind::occ_integrator, "occ_integrator"},
    {ControllerKind::occ_dual_input, "occ_dual_input"},
    {ControllerKind::manual, "manual"},
};
}  // namespace

std::string_view to_string(ControllerKind kind) {
  return name_of(kKindNames, kind);
}

ControllerKind controller_kind_from_string(std::string_view name) {
  return value_named(kKindNames, name, "controller kind");
}

void validate(const Limits& limits) {
  if (!std::isfinite(limits.u_min) || !std::isfinite(limits.u_max) ||
      !(limits.u_min < limits.u_max)) {
    throw InvalidArgument(
        "controller limits need finite u_min < u_max, got u_min = " + std::to_string(limits.u_min) +
        ", u_max = " + std::to_string(limits.u_max));
  }
}

bool has_integral_action(const lti::StateSpace& controller) {
  if (controller.a.rows() == 0) return false;
  const Eigen::VectorXcd eig = controller.a.eigenvalues();
  const double scale = std::max(1.0, controller.a.norm());
  // Eigenvalues of an integrator chain are only accurate to ~sqrt(eps); 1e-7 is well inside any
  // real controller pole (the slowest designed poles are ~1e-2 rad/s).
  const double tol = 1e-7 * scale;
  const std::complex<double> target = controller.is_discrete() ? 1.0 : 0.0;
  return std::any_of(eig.begin(), eig.end(),
                     [&](const std::complex<double>& p) { return std::abs(p - target) < tol; });
}

void validate(const Controller& controller) {
  validate(controller.limits);
  lti::validate(controller.discrete);
  if (!controller.discrete.is_discrete())
    throw InvalidArgument("controller: the discrete part needs ts > 0");
  if (!controller.discrete.is_siso())
    throw InvalidArgument("controller: the discrete part must be SISO (error -> command)");
  if (controller.continuous) {
    lti::validate(*controller.continuous);
    if (controller.continuous->is_discrete())
      throw InvalidArgument("controller: the continuous part has ts > 0");
    if (!controller.continuous->is_siso())
      throw InvalidArgument("controller: the continuous part must be SISO");
  }
}

lti::StateSpace controller_at_period(const lti::StateSpace& k, double ts) {
  if (!(ts > 0.0) || !std::isfinite(ts))
    throw InvalidArgument("bench period must be positive, got " + std::to_string(ts));
  if (!k.is_discrete()) return lti::c2d(k, ts, lti::Discretization::tustin);
  if (std::abs(k.ts - ts) <= 1e-12 * ts) return k;
  return lti::c2d(lti::d2c(k, lti::Discretization::tustin), ts, lti::Discretization::tustin);
}

}  // namespace vvt::control
