#pragma once
// Reading the plant of `vvtctl design` / `vvtctl analyze`: --model FILE (any Model JSON, including
// the output of `vvtctl identify`) or --num/--den (a transfer function, continuous unless
// --model-ts T is given). Throws UsageError / runtime errors with a one-line reason.

#include <fstream>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "arguments.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvtctl {

inline nlohmann::json read_json_file(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(what + " " + path + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(what + " " + path + ": malformed JSON: " + e.what());
  }
}

// With a domain (vvtctl design), a --model file gives the plant of that domain
// (api::design_plant_from_json) and a --num/--den plant is converted to it likewise.
inline vvt::lti::StateSpace read_model_input(
    const ParsedArguments& parsed, std::optional<vvt::api::DesignDomain> domain = std::nullopt) {
  const bool file = parsed.has("model");
  const bool tf = parsed.has("num") || parsed.has("den");
  if (file == tf) throw UsageError("give the plant as --model M.json or as --num ... --den ...");
  if (file) {
    const std::string path = *parsed.value("model");
    try {
      const nlohmann::json j = read_json_file(path, "model");
      return domain ? vvt::api::design_plant_from_json(j, *domain, "model")
                    : vvt::api::model_from_json(j, "model");
    } catch (const vvt::api::JsonError& e) {
      throw std::runtime_error(path + ": " + e.what());
    }
  }
  const auto num = parsed.numbers("num"), den = parsed.numbers("den");
  if (!num || !den) throw UsageError("--num and --den must both be given");
  vvt::lti::TransferFunction g;
  g.num = Eigen::Map<const Eigen::VectorXd>(num->data(), static_cast<Eigen::Index>(num->size()));
  g.den = Eigen::Map<const Eigen::VectorXd>(den->data(), static_cast<Eigen::Index>(den->size()));
  g.ts = parsed.number("model-ts").value_or(0.0);
  const vvt::lti::StateSpace plant = vvt::lti::to_state_space(g);
  return domain ? vvt::api::plant_in_domain(plant, *domain) : plant;
}

}  // namespace vvtctl
