#pragma once
// Job parameters -> core options, and the executors of each job kind. The mapping of results to
// JSON is the shared one of vvt_api, so a server job and the offline vvtctl verb give the same
// output for the same input.

#include <string>

#include <nlohmann/json.hpp>

#include "job_runner.hpp"

namespace vvt::server {

// 400 (wrong type, unknown field) / 422 (out of range) Problems naming "params.<field>".
void check_job_params(const std::string& kind, const nlohmann::json& params);

JobCommit run_identify_job(Store& store, const JobInput& job);
JobCommit run_design_job(Store& store, const JobInput& job);
JobCommit run_analyze_job(Store& store, const JobInput& job);

}  // namespace vvt::server
