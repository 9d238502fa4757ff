// The names of identify()'s options and warnings, as the CLI, the REST API and the Model JSON
// spell them.
#include <string>

#include "vvt/error.hpp"
#include "vvt/ident/identify.hpp"

namespace vvt::ident {

const char* to_string(IdentifyMethod method) {
  return method == IdentifyMethod::indirect ? "indirect" : "direct";
}

const char* to_string(IdentifyCovariance covariance) {
  return covariance == IdentifyCovariance::data ? "data" : "markov";
}

const char* to_string(IdentifyRefinement refinement) {
  return refinement == IdentifyRefinement::oe ? "oe" : "none";
}

IdentifyRefinement identify_refinement_from_string(const std::string& text) {
  if (text == "oe") return IdentifyRefinement::oe;
  if (text == "none") return IdentifyRefinement::none;
  throw InvalidArgument("unknown refinement '" + text + "' (none | oe)");
}

const char* to_string(IdentifyWarningCode code) {
  switch (code) {
    case IdentifyWarningCode::indirect_periodic_loop:
      return "indirect_periodic_loop";
    case IdentifyWarningCode::weak_order_gap:
      return "weak_order_gap";
    case IdentifyWarningCode::ill_conditioned_estimator:
      return "ill_conditioned_estimator";
    case IdentifyWarningCode::residual_correlated_with_excitation:
      return "residual_correlated_with_excitation";
    case IdentifyWarningCode::refinement_failed:
      return "refinement_failed";
    case IdentifyWarningCode::unresolved_mode:
      return "unresolved_mode";
  }
  return "unknown";
}

const char* to_string(UnresolvedMode::Kind kind) {
  return kind == UnresolvedMode::Kind::aliased ? "aliased" : "sub_tick";
}

IdentifyCovariance identify_covariance_from_string(const std::string& text) {
  if (text == "markov") return IdentifyCovariance::markov;
  if (text == "data") return IdentifyCovariance::data;
  throw InvalidArgument("unknown covariance source '" + text + "' (markov | data)");
}

IdentifyMethod identify_method_from_string(const std::string& text) {
  if (text == "indirect") return IdentifyMethod::indirect;
  if (text == "direct") return IdentifyMethod::direct;
  throw InvalidArgument("unknown identification method '" + text + "' (indirect | direct)");
}

}  // namespace vvt::ident
