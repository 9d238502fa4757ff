#pragma once
// The check a controller passes before it may reach a bench: on every model it is validated
// against, the sampled bench loop (controller every 5 ms tick, the cam measurement every `ratio`
// ticks at the model's rpm) is stable, and the gain and phase margins of the loop at the tick
// rate are at least the configured minima.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "repositories.hpp"
#include "vvt/control/controller.hpp"

namespace vvt::server {

struct DeployMinima {
  double gain_margin_db = 6.0;  // classical minima for a loop that must tolerate plant change
  double phase_margin_deg = 30.0;
};

struct ValidationModel {
  std::int64_t id = 0;
  std::string name;
  std::optional<double> rpm;
  nlohmann::json body;  // Model JSON (with "continuous" for identified models)
};

struct DeployValidation {
  bool passed = false;
  std::string failure;    // the first failing model and check, for the 422
  nlohmann::json report;  // {"minima", "models": [{id, name, rpm, ratio, stable, spectral_radius,
                          //   gain_margin_db, phase_margin_deg, passed, reason}]}
};

// The models a controller is validated on: the given family's, else its own model's family, else
// its own model alone (ordered by rpm, oil pressure, id). 404 Problem if the controller does not
// exist.
std::vector<ValidationModel> load_validation_models(Repositories& repos, std::int64_t controller_id,
                                                    std::optional<std::int64_t> family_id);

DeployValidation validate_for_bench(const control::Controller& controller,
                                    const std::vector<ValidationModel>& models,
                                    const DeployMinima& minima);

}  // namespace vvt::server
