#pragma once
// Job parameters -> core options: the "params" member of an identify, design or analyze job,
// read as vvtctl reads the same options, with 400 (wrong type, unknown field) / 422 (out of
// range) Problems naming "params.<field>". The executors that use them are in job_executors.hpp.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "vvt/api/loop_report.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/ident/identify.hpp"

namespace vvt::server {

// params of an identify job; kp defaults to the experiment's "# kp:". check_only: the
// experiment is not at hand yet (at submission), so what needs it is not checked.
ident::IdentifyOptions identify_options(const nlohmann::json& params,
                                        std::optional<double> metadata_kp, bool check_only);

// params of a design job.
struct DesignParams {
  // The paper's design on the model's continuous form by default: the direct discrete design on
  // the 5 ms model ignores the multirate measurement and overshoots more than the PI on the bench.
  api::DesignDomain domain = api::DesignDomain::continuous;
  bool pi = false;
  double kp = 0.2, ki = 0.1;  // PI baseline (Eq. 26)
  control::OccDesignSpec occ;
};
DesignParams design_params(const nlohmann::json& params);

// params of an analyze job, as the options of vvtctl analyze.
api::LoopReportOptions analyze_params(const nlohmann::json& params);

// Checks a submitted job's params (the kind is already known to be valid).
void check_job_params(const std::string& kind, const nlohmann::json& params);

}  // namespace vvt::server
