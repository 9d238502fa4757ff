#include "job_kinds.hpp"

#include "comparison_report.hpp"
#include "config.hpp"
#include "experiment_records.hpp"
#include "job_executors.hpp"
#include "job_params.hpp"
#include "json_input.hpp"
#include "model_records.hpp"
#include "problem.hpp"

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

void check_job_references(Database& db, const json& request) {
  auto require = [&](const char* table, const char* key, const char* what) {
    if (!request.contains(key)) return;
    const auto id = request[key].get<std::int64_t>();
    auto s = db.prepare(std::string("SELECT 1 FROM ") + table + " WHERE id = ?");
    s->bind(1, id);
    if (!s->step())
      throw unprocessable(std::string(what) + " " + std::to_string(id) + " does not exist", key);
  };
  require("experiments", "experiment_id", "experiment");
  require("families", "family_id", "family");
  require("models", "model_id", "model");
  require("controllers", "controller_id", "controller");
  require("campaigns", "campaign_id", "campaign");
}

void register_job_executors(JobRunner& runner, CampaignRepository& campaigns,
                            const DeployMinima& minima) {
  runner.set_executor("identify", run_identify_job);
  runner.set_executor("design", run_design_job);
  runner.set_executor("analyze", run_analyze_job);
  runner.set_executor("compare", [&campaigns, minima](Store& store, const JobInput& job) {
    return run_compare_job(store, campaigns, minima, job);
  });
}

}  // namespace vvt::server
