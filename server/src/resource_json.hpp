#pragma once
// The REST representation of each stored record (design.md section 4): the repositories give
// records, the routes answer with these.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_repository.hpp"
#include "controller_repository.hpp"
#include "experiment_repository.hpp"
#include "family_repository.hpp"
#include "job_repository.hpp"
#include "model_repository.hpp"
#include "token_repository.hpp"

namespace vvt::server {

nlohmann::json token_json(const TokenRecord& t);
nlohmann::json bench_json(const BenchRecord& b);  // without "live" (the agent hub's)
nlohmann::json experiment_json(const ExperimentRecord& e);
// The Model JSON members plus id, name, kind, source, experiment_id, family_id, job_id,
// operating_point, created_at.
nlohmann::json model_json(const ModelRecord& m);
// The same as text, spliced from the stored body without parsing it (the hot path of
// GET /models/{id}: bodies are large).
std::string model_text(const ModelRecord& m);
// The stored Model JSON only.
nlohmann::json model_body(const ModelRecord& m);
// members: the family's models (in_family), shown as id, name and operating point.
nlohmann::json family_json(const FamilyRecord& f, const std::vector<ModelRecord>& members);
// The Controller JSON plus id, name, kind, source, model_id, job_id, created_at.
nlohmann::json controller_json(const ControllerRecord& c);
nlohmann::json controller_body(const ControllerRecord& c);
nlohmann::json job_json(const JobRecord& j);

}  // namespace vvt::server
