#include "vvt/control/design_info.hpp"

#include <string>
#include <utility>

#include "vvt/name_table.hpp"

namespace vvt::control {

namespace {

constexpr std::pair<OccUpdate, std::string_view> kUpdateNames[] = {
    {OccUpdate::fixed, "fixed"},
    {OccUpdate::secant, "secant"},
};
constexpr std::pair<DesignMethod, std::string_view> kMethodNames[] = {
    {DesignMethod::iteration, "iteration"},
    {DesignMethod::bracketing, "bracketing"},
    {DesignMethod::fixed_q, "fixed_q"},
};
constexpr std::pair<DesignVerdict, std::string_view> kVerdictNames[] = {
    {DesignVerdict::converged, "converged"},
    {DesignVerdict::inactive_constraint, "inactive_constraint"},
    {DesignVerdict::fixed_q, "fixed_q"},
    {DesignVerdict::given, "given"},
};

}  // namespace

std::string_view to_string(OccUpdate update) {
  return name_of(kUpdateNames, update);
}
OccUpdate occ_update_from_string(std::string_view name) {
  return value_named(kUpdateNames, name, "OCC update");
}

std::string_view to_string(DesignMethod method) {
  return name_of(kMethodNames, method);
}
DesignMethod design_method_from_string(std::string_view name) {
  return value_named(kMethodNames, name, "design method");
}

std::string_view to_string(DesignVerdict verdict) {
  return name_of(kVerdictNames, verdict);
}
DesignVerdict design_verdict_from_string(std::string_view name) {
  return value_named(kVerdictNames, name, "design verdict");
}

std::string_view describe(DesignVerdict verdict) {
  switch (verdict) {
    case DesignVerdict::converged:
      return "every variance bound is met with equality";
    case DesignVerdict::inactive_constraint:
      return "a variance bound is met without any weight on its output: no control is needed at "
             "that bound (the controller does not act on that output)";
    case DesignVerdict::fixed_q:
      return "the output weight was given; no variance bound was imposed";
    case DesignVerdict::given:
      return "the controller was given, not designed";
  }
  return "";
}

}  // namespace vvt::control
