#include "job_kinds.hpp"

#include "comparison_report.hpp"
#include "config.hpp"
#include "job_executors.hpp"
#include "job_params.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

bool is_job_kind(const std::string& kind) {
  return kind == "identify" || kind == "design" || kind == "analyze" || kind == "compare";
}

json normalize_job_request(const json& body) {
  ObjectReader in(body, "");
  const std::string kind = in.required_string("kind", 20);
  if (!is_job_kind(kind)) {
    throw unprocessable("kind must be identify, design, analyze or compare", "kind");
  }
  json request = {{"kind", kind}};
  if (kind == "identify") {
    request["experiment_id"] = in.required_id("experiment_id");
    if (auto family = in.optional_id("family_id")) request["family_id"] = *family;
    if (auto name = in.optional_string("name", 200)) request["name"] = *name;
  } else if (kind == "design") {
    request["model_id"] = in.required_id("model_id");
    if (auto name = in.optional_string("name", 200)) request["name"] = *name;
  } else if (kind == "analyze") {
    request["model_id"] = in.required_id("model_id");
    request["controller_id"] = in.required_id("controller_id");
  } else {
    request["campaign_id"] = in.required_id("campaign_id");
  }
  if (auto limit = in.optional_integer("time_limit_s")) {
    if (*limit < 1 || *limit > kMaxJobTimeLimitS) {
      throw unprocessable("time_limit_s must be 1 to " + std::to_string(kMaxJobTimeLimitS) + " s",
                          "time_limit_s");
    }
    request["time_limit_s"] = *limit;
  }
  const json* params = in.optional_object("params");
  request["params"] = params ? *params : json::object();
  in.done();
  check_job_params(kind, request["params"]);  // throws 400/422 naming params.<field>
  return request;
}

void check_job_references(Repositories& repos, const json& request) {
  auto require = [&](const char* key, const char* what, auto&& exists) {
    if (!request.contains(key)) return;
    const auto id = request[key].get<std::int64_t>();
    if (!exists(id)) throw missing_reference(what, id, key);
  };
  require("experiment_id", "experiment", [&](auto id) { return repos.experiments.exists(id); });
  require("family_id", "family", [&](auto id) { return repos.families.exists(id); });
  require("model_id", "model", [&](auto id) { return repos.models.exists(id); });
  require("controller_id", "controller", [&](auto id) { return repos.controllers.exists(id); });
  require("campaign_id", "campaign", [&](auto id) { return repos.campaigns.get(id).has_value(); });
}

void register_job_executors(JobRunner& runner, Repositories& repos, const DeployMinima& minima) {
  runner.set_executor("identify",
                      [&repos](const JobInput& job) { return run_identify_job(repos, job); });
  runner.set_executor("design",
                      [&repos](const JobInput& job) { return run_design_job(repos, job); });
  runner.set_executor("analyze",
                      [&repos](const JobInput& job) { return run_analyze_job(repos, job); });
  runner.set_executor("compare", [&repos, minima](const JobInput& job) {
    return run_compare_job(repos, minima, job);
  });
}

}  // namespace vvt::server
