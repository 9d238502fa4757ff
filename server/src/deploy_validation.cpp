#include "deploy_validation.hpp"

#include <cmath>

#include "problem.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/control/loop_analysis.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

// The plant at the controller's period: a discrete model at that period as it is, otherwise the
// continuous model (the body's own, or its "continuous" part) discretised with a zero-order hold.
lti::StateSpace plant_at(const json& body, double ts) {
  const lti::StateSpace m = api::model_from_json(body, "model");
  if (m.is_discrete() && std::abs(m.ts - ts) <= 1e-9 * ts) return m;
  if (!m.is_discrete()) return lti::c2d(m, ts, lti::Discretization::zoh);
  if (body.contains("continuous") && body["continuous"].is_object()) {
    return lti::c2d(api::model_from_json(body["continuous"], "model.continuous"), ts,
                    lti::Discretization::zoh);
  }
  throw InvalidArgument("the model is discrete at " + std::to_string(m.ts) +
                        " s and has no continuous part to resample");
}

}  // namespace

DeployValidation validate_for_bench(const control::Controller& controller,
                                    const std::vector<ValidationModel>& models,
                                    const DeployMinima& minima) {
  DeployValidation out;
  out.passed = !models.empty();
  json items = json::array();
  const double ts = controller.discrete.ts;
  for (const auto& model : models) {
    json item = {{"id", model.id},
                 {"name", model.name},
                 {"rpm", model.rpm ? json(*model.rpm) : json(nullptr)}};
    std::string reason;
    try {
      const lti::StateSpace plant = plant_at(model.body, ts);
      // Four cam events per engine cycle of 120/rpm s.
      const double measurement_period = 30.0 / model.rpm.value_or(1500.0);
      const int ratio = std::max(1, static_cast<int>(std::lround(measurement_period / ts)));
      const auto multirate = control::analyze_multirate_loop(plant, controller.discrete, ratio);
      const auto loop = control::analyze_loop(plant, controller.discrete);
      item["ratio"] = ratio;
      item["stable"] = multirate.stable;
      item["spectral_radius"] = multirate.spectral_radius;
      item["gain_margin_db"] = api::finite_or_null(loop.gain_margin_db);
      item["phase_margin_deg"] = api::finite_or_null(loop.phase_margin_deg);
      if (!multirate.stable) {
        reason = "the sampled bench loop is unstable (spectral radius " +
                 std::to_string(multirate.spectral_radius) + " at ratio " + std::to_string(ratio) +
                 ")";
      } else if (loop.gain_margin_db < minima.gain_margin_db) {
        reason = "gain margin " + std::to_string(loop.gain_margin_db) + " dB is below " +
                 std::to_string(minima.gain_margin_db) + " dB";
      } else if (loop.phase_margin_deg < minima.phase_margin_deg) {
        reason = "phase margin " + std::to_string(loop.phase_margin_deg) + " deg is below " +
                 std::to_string(minima.phase_margin_deg) + " deg";
      }
    } catch (const std::exception& e) {
      reason = std::string("cannot be analysed: ") + e.what();
    }
    item["passed"] = reason.empty();
    item["reason"] = reason;
    if (!reason.empty() && out.passed) {
      out.passed = false;
      out.failure = "model " + std::to_string(model.id) +
                    (model.name.empty() ? "" : " (" + model.name + ")") + ": " + reason;
    }
    items.push_back(std::move(item));
  }
  if (models.empty()) out.failure = "no model to validate the controller against";
  out.report = {
      {"minima",
       {{"gain_margin_db", minima.gain_margin_db}, {"phase_margin_deg", minima.phase_margin_deg}}},
      {"models", std::move(items)},
      {"passed", out.passed}};
  return out;
}

std::vector<ValidationModel> load_validation_models(Repositories& repos, std::int64_t controller_id,
                                                    std::optional<std::int64_t> family_id) {
  const auto controller = repos.controllers.get(controller_id);
  if (!controller) throw not_found_problem("controller", controller_id);
  const auto own = controller->model_id ? repos.models.get(*controller->model_id) : std::nullopt;
  if (!family_id && own) family_id = own->family_id;
  std::vector<ModelRecord> models;
  if (family_id) {
    models = repos.models.in_family(*family_id, true);
  } else if (own) {
    models.push_back(*own);
  }
  std::vector<ValidationModel> out;
  for (const auto& m : models) out.push_back({m.id, m.name, m.rpm, model_body(m)});
  return out;
}

}  // namespace vvt::server
