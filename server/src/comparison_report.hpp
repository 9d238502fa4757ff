#pragma once
// The compare job: builds a campaign's report (api/campaign.md) from the steps the campaign
// recorded and stores it on the campaign. Everything in it is measured or recomputed here from
// stored rows: Table 3 from the step-test experiments' samples, the lineage from the experiments'
// own configuration, each design's pre-deploy validation on the family, the family's Bode curves.
// The client's step results only say which rows to read.

#include <string>

#include <nlohmann/json.hpp>

#include "deploy_validation.hpp"
#include "job_runner.hpp"
#include "repositories.hpp"
#include "vvt/ident/multirate_record.hpp"

namespace vvt::server {

struct CompareOptions {
  double settling_band_deg = 1.0;  // the paper's 20 deg steps: 5 %, one quantisation step
  double effort_window_s = 3.0;
  double before_s = 0.5;  // u_before: the mean command over this long before the step
};

// 400/422 naming params.<field>.
CompareOptions compare_options(const nlohmann::json& params);

// Advance and retard metrics of one recorded step test (steps_deg, each held hold_s):
// {"advance": {...}, "retard": {...}} as in the report's table3 rows; a transition the plan does
// not contain is null. Exposed for the tests.
nlohmann::json step_test_metrics(const ident::MultirateRecord& record,
                                 const std::vector<double>& steps_deg, double hold_s,
                                 const CompareOptions& options);

JobCommit run_compare_job(Repositories& repos, const DeployMinima& minima, const JobInput& job);

}  // namespace vvt::server
