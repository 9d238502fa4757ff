#include "job_executors.hpp"

#include "job_params.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/api/identification_json.hpp"
#include "vvt/api/loop_report.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/control/pi_controller.hpp"
#include "vvt/ident/identify.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::server {

using nlohmann::json;

JobCommit run_identify_job(Repositories& repos, const JobInput& job) {
  const auto experiment_id = job.request.at("experiment_id").get<std::int64_t>();
  StoredExperiment e = found(repos.experiments.load(experiment_id), "experiment", experiment_id);
  job.set_progress(0.2);
  const ident::IdentifyOptions options =
      identify_options(job.request.at("params"), e.metadata.kp, false);
  const ident::IdentificationResult result = ident::identify(e.record, options);
  job.set_progress(0.9);
  NewModel model;
  model.name =
      job.request.value("name", "identified from experiment " + std::to_string(experiment_id));
  model.kind = "open";
  model.source = "identified";
  model.experiment_id = experiment_id;
  model.job_id = job.id;
  if (job.request.contains("family_id"))
    model.family_id = job.request["family_id"].get<std::int64_t>();
  model.rpm = e.metadata.rpm;
  model.oil_psi = e.metadata.oil_psi;
  model.oil_temp_c = e.metadata.oil_temp_c;
  model.body = api::identification_to_json(result);  // the same JSON as vvtctl identify
  return [&repos, model] { return json{{"model_id", repos.models.insert(model)}}; };
}

JobCommit run_design_job(Repositories& repos, const JobInput& job) {
  const auto model_id = job.request.at("model_id").get<std::int64_t>();
  const json body = model_body(found(repos.models.get(model_id), "model", model_id));
  DesignParams params = design_params(job.request.at("params"));
  params.occ.options.stop_requested = job.stop_callback();  // a cancel stops the weight iteration
  const lti::StateSpace plant = api::design_plant_from_json(body, params.domain);
  job.set_progress(0.2);
  const control::Controller k =
      params.pi
          ? control::pi_controller(params.kp, params.ki, params.occ.bench_ts, params.occ.limits)
          : control::design_occ_controller(plant, params.occ);
  job.set_progress(0.9);
  NewController c;
  c.name = job.request.value(
      "name", std::string(control::to_string(k.kind)) + " for model " + std::to_string(model_id));
  c.kind = std::string(control::to_string(k.kind));
  c.source = "designed";
  c.model_id = model_id;
  c.job_id = job.id;
  c.body = api::controller_to_json(k);
  return [&repos, c] { return json{{"controller_id", repos.controllers.insert(c)}}; };
}

JobCommit run_analyze_job(Repositories& repos, const JobInput& job) {
  const auto model_id = job.request.at("model_id").get<std::int64_t>();
  const auto controller_id = job.request.at("controller_id").get<std::int64_t>();
  const json model = model_body(found(repos.models.get(model_id), "model", model_id));
  const json controller =
      controller_body(found(repos.controllers.get(controller_id), "controller", controller_id));
  const api::LoopReportOptions options = analyze_params(job.request.at("params"));
  const lti::StateSpace plant = api::model_from_json(model, "model");
  const control::Controller k = api::controller_from_json(controller, "controller");
  job.set_progress(0.2);
  const json result = {{"model_id", model_id},
                       {"controller_id", controller_id},
                       {"analysis", api::loop_report(plant, k, options)}};  // as vvtctl analyze
  job.set_progress(0.9);
  return [result] { return result; };
}

}  // namespace vvt::server
