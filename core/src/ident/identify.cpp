#include "vvt/ident/identify.hpp"

#include "identify_stages.hpp"

namespace vvt::ident {

IdentificationResult identify(const MultirateRecord& record, const IdentifyOptions& options) {
  namespace stage = identify_stages;
  const stage::Plan plan = stage::make_plan(record, options);
  IdentificationResult result;
  result.method = options.method;
  result.q = plan.q;
  stage::estimate_markov(record, options, plan, result);
  const std::optional<std::string> no_zoh_equivalent =
      stage::realize(record, options, plan, result);
  const std::optional<lti::StateSpace> refined =
      stage::refine(record, options, plan, no_zoh_equivalent, result);
  stage::diagnose(record, options, plan, refined, result);
  return result;
}

}  // namespace vvt::ident
