#include "vvt/sim/experiment_plan.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vvt/error.hpp"
#include "vvt/ident/prbs.hpp"

namespace vvt::sim {

namespace {

void require_plan(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument("experiment plan: " + what);
}

bool finite(double x) {
  return std::isfinite(x);
}

long ticks_for(double seconds, double period_s) {
  return std::lround(seconds / period_s);
}

struct NaturalTicks {
  double period_s;
  long operator()(const PrbsIdPlan& p) const {
    return 2L * ident::prbs_length(p.prbs_order) * p.hold * p.periods;
  }
  long operator()(const StepTestPlan& p) const {
    return static_cast<long>(p.steps_deg.size()) * ticks_for(p.hold_s, period_s);
  }
  long operator()(const OpenLoopPlan& p) const { return ticks_for(p.duration_s, period_s); }
};

}  // namespace

std::string_view plan_name(const ExperimentPlan& plan) {
  switch (plan.kind.index()) {
    case 0:
      return "prbs_id";
    case 1:
      return "step_test";
    default:
      return "open_loop";
  }
}

void validate(const ExperimentPlan& plan) {
  require_plan(finite(plan.u0), "u0 must be finite");
  if (plan.duration_s) {
    require_plan(finite(*plan.duration_s) && *plan.duration_s > 0.0, "duration must be > 0 s");
  }
  if (const auto* p = std::get_if<PrbsIdPlan>(&plan.kind)) {
    require_plan(finite(p->kp) && p->kp > 0.0, "prbs_id kp must be > 0 V/deg");
    // Only the orders the generator has feedback taps for (a plan must not fail when it runs).
    require_plan(ident::prbs_order_supported(p->prbs_order),
                 "prbs_id PRBS order must be in " + std::to_string(ident::kMinPrbsOrder) + " ... " +
                     std::to_string(ident::kMaxPrbsOrder));
    require_plan(finite(p->amplitude_deg) && p->amplitude_deg > 0.0,
                 "prbs_id amplitude must be > 0 deg");
    require_plan(finite(p->nominal_deg), "prbs_id nominal phase must be finite");
    require_plan(p->periods >= 1 && p->periods <= 100, "prbs_id periods must be in 1 ... 100");
    require_plan(p->hold >= 1 && p->hold <= 1000, "prbs_id hold must be in 1 ... 1000 ticks");
    require_plan(finite(p->settle_s) && p->settle_s >= 0.0, "prbs_id settle time must be >= 0 s");
  } else if (const auto* s = std::get_if<StepTestPlan>(&plan.kind)) {
    control::validate(s->controller);
    require_plan(!s->steps_deg.empty(), "step_test needs at least one reference level");
    for (double level : s->steps_deg)
      require_plan(finite(level), "step_test levels must be finite");
    require_plan(finite(s->hold_s) && s->hold_s > 0.0, "step_test hold must be > 0 s");
    require_plan(finite(s->settle_s) && s->settle_s >= 0.0, "step_test settle time must be >= 0 s");
  } else {
    const auto& o = std::get<OpenLoopPlan>(plan.kind);
    require_plan(!o.volts.empty(), "open_loop needs at least one voltage");
    require_plan(o.switch_times_s.size() + 1 == o.volts.size(),
                 "open_loop needs one switch time fewer than voltages");
    for (double v : o.volts) require_plan(finite(v), "open_loop voltages must be finite");
    for (std::size_t i = 0; i < o.switch_times_s.size(); ++i) {
      require_plan(finite(o.switch_times_s[i]) && o.switch_times_s[i] >= 0.0,
                   "open_loop switch times must be >= 0 s");
      require_plan(i == 0 || o.switch_times_s[i] > o.switch_times_s[i - 1],
                   "open_loop switch times must increase");
    }
    require_plan(finite(o.duration_s) && o.duration_s > 0.0, "open_loop duration must be > 0 s");
  }
}

long recorded_ticks(const ExperimentPlan& plan, double period_s) {
  if (!(std::isfinite(period_s) && period_s > 0.0)) {
    throw InvalidArgument("experiment plan: control period must be > 0 s");
  }
  const long n = plan.duration_s ? ticks_for(*plan.duration_s, period_s)
                                 : std::visit(NaturalTicks{period_s}, plan.kind);
  if (n < 1) throw InvalidArgument("experiment plan: the record would be shorter than one tick");
  return n;
}

Eigen::VectorXd plan_schedule(const ExperimentPlan& plan, double period_s) {
  validate(plan);
  const long n = recorded_ticks(plan, period_s);
  Eigen::VectorXd values(n);
  if (const auto* p = std::get_if<PrbsIdPlan>(&plan.kind)) {
    const Eigen::VectorXd prbs = ident::inverse_prbs(
        {.order = p->prbs_order, .amplitude = p->amplitude_deg, .hold = p->hold, .periods = 1});
    for (long k = 0; k < n; ++k) values(k) = p->nominal_deg + prbs(k % prbs.size());
  } else if (const auto* s = std::get_if<StepTestPlan>(&plan.kind)) {
    const long per_level = std::max(1L, ticks_for(s->hold_s, period_s));
    const long last = static_cast<long>(s->steps_deg.size()) - 1;
    for (long k = 0; k < n; ++k) {
      values(k) = s->steps_deg[static_cast<std::size_t>(std::min(k / per_level, last))];
    }
  } else {
    const auto& o = std::get<OpenLoopPlan>(plan.kind);
    std::size_t segment = 0;
    for (long k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) * period_s;
      while (segment < o.switch_times_s.size() && t >= o.switch_times_s[segment] - 1e-12) {
        ++segment;
      }
      values(k) = o.volts[segment];
    }
  }
  return values;
}

double settle_reference(const ExperimentPlan& plan) {
  if (const auto* p = std::get_if<PrbsIdPlan>(&plan.kind)) return p->nominal_deg;
  if (const auto* s = std::get_if<StepTestPlan>(&plan.kind)) return s->steps_deg.front();
  return std::get<OpenLoopPlan>(plan.kind).volts.front();
}

double settle_duration_s(const ExperimentPlan& plan) {
  if (const auto* p = std::get_if<PrbsIdPlan>(&plan.kind)) return p->settle_s;
  if (const auto* s = std::get_if<StepTestPlan>(&plan.kind)) return s->settle_s;
  return 0.0;
}

}  // namespace vvt::sim
