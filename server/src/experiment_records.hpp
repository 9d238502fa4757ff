#pragma once
// Loading an experiment's samples and metadata from the store (for export and for jobs).

#include <cstdint>

#include <nlohmann/json.hpp>

#include "database.hpp"
#include "vvt/api/experiment_csv.hpp"

namespace vvt::server {

struct StoredExperiment {
  std::int64_t id = 0;
  api::ExperimentMetadata metadata;
  ident::MultirateRecord record;
};

nlohmann::json metadata_to_json(const api::ExperimentMetadata& metadata);
api::ExperimentMetadata metadata_from_json(const nlohmann::json& j);

// 404 Problem if there is no such experiment.
StoredExperiment load_experiment(Database& db, std::int64_t id);

}  // namespace vvt::server
