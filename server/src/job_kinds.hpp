#pragma once
// The job kinds: identify (experiment -> model), design (model -> controller), analyze (model +
// controller -> loop metrics), compare (campaign -> its report). Submissions are checked here
// before they are queued, with the same option mapping the executors use, so a job that is accepted
// has valid options.

#include <string>

#include <nlohmann/json.hpp>

#include "deploy_validation.hpp"
#include "job_runner.hpp"
#include "repositories.hpp"

namespace vvt::server {

bool is_job_kind(const std::string& kind);

// Checks the shape of a submission ({"kind", ids, "params"}) and returns the request to store
// (params normalised to an object). 400/422 Problems naming the field.
nlohmann::json normalize_job_request(const nlohmann::json& body);
// 422 naming the field if a referenced experiment, model, controller or family does not exist.
void check_job_references(Repositories& repos, const nlohmann::json& request);

void register_job_executors(JobRunner& runner, Repositories& repos, const DeployMinima& minima);

}  // namespace vvt::server
