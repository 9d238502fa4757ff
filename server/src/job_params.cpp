#include "job_params.hpp"

#include <stdexcept>

#include "experiment_records.hpp"
#include "json_input.hpp"
#include "model_records.hpp"
#include "problem.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/identify.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

// params of an identify job -> IdentifyOptions; kp defaults to the experiment's "# kp:".
ident::IdentifyOptions identify_options(const json& params, std::optional<double> metadata_kp) {
  ObjectReader in(params, "params");
  ident::IdentifyOptions o;
  if (auto method = in.optional_string("method", 20)) {
    if (*method != "indirect" && *method != "direct") {
      throw unprocessable("params.method must be indirect or direct", "params.method");
    }
    o.method = ident::identify_method_from_string(*method);
  }
  if (auto q = in.optional_integer("markov")) {
    if (*q < 0 || *q > 10000)
      throw unprocessable("params.markov must be in [0, 10000]", "params.markov");
    o.markov_count = static_cast<int>(*q);
  }
  if (const json* order = in.optional_value("order")) {
    if (order->is_string() && order->get<std::string>() == "auto") {
      o.order = 0;
    } else {
      auto n = in.optional_integer("order");
      if (*n < 0 || *n > 200)
        throw unprocessable("params.order must be in [0, 200]", "params.order");
      o.order = static_cast<int>(*n);
    }
  }
  if (auto m = in.optional_integer("max_auto_order")) {
    if (*m < 1 || *m > 200) {
      throw unprocessable("params.max_auto_order must be in [1, 200]", "params.max_auto_order");
    }
    o.max_auto_order = static_cast<int>(*m);
  }
  if (metadata_kp) o.kp = *metadata_kp;
  if (auto kp = in.optional_number("kp")) o.kp = *kp;
  if (o.kp <= 0) throw unprocessable("params.kp must be positive", "params.kp");
  if (auto f = in.optional_number("remove_mode_hz")) {
    if (*f <= 0)
      throw unprocessable("params.remove_mode_hz must be positive", "params.remove_mode_hz");
    o.remove_mode_hz = *f;
  }
  if (auto r = in.optional_number("reference_nominal")) o.reference_nominal = *r;
  if (auto s = in.optional_number("settle_s")) {
    if (*s < 0) throw unprocessable("params.settle_s must not be negative", "params.settle_s");
    o.settle_s = *s;
  }
  if (auto l = in.optional_integer("impulse_length")) {
    if (*l < 0 || *l > 100000) {
      throw unprocessable("params.impulse_length must be in [0, 100000]", "params.impulse_length");
    }
    o.impulse_length = static_cast<int>(*l);
  }
  if (auto d = in.optional_bool("drift")) o.drift = *d;
  in.done();
  return o;
}

}  // namespace

void check_job_params(const std::string& kind, const json& params) {
  if (kind == "identify") {
    (void)identify_options(params, std::nullopt);
  } else if (kind == "design") {
    (void)params;
  } else if (kind == "analyze") {
    (void)params;
  }
}

JobCommit run_identify_job(Store& store, const JobInput& job) {
  const auto experiment_id = job.request.at("experiment_id").get<std::int64_t>();
  StoredExperiment e =
      store.with_db([&](Database& db) { return load_experiment(db, experiment_id); });
  job.set_progress(0.2);
  const ident::IdentifyOptions options = identify_options(job.request.at("params"), e.metadata.kp);
  const ident::IdentificationResult result = ident::identify(e.record, options);
  job.set_progress(0.9);
  NewModel model;
  model.name =
      job.request.value("name", "identified from experiment " + std::to_string(experiment_id));
  model.kind = "open";
  model.source = "identified";
  model.experiment_id = experiment_id;
  if (job.request.contains("family_id"))
    model.family_id = job.request["family_id"].get<std::int64_t>();
  model.rpm = e.metadata.rpm;
  model.oil_psi = e.metadata.oil_psi;
  model.oil_temp_c = e.metadata.oil_temp_c;
  model.body = api::model_to_json(result.open_loop);
  return [model](Database& db) { return json{{"model_id", insert_model(db, model)}}; };
}

JobCommit run_design_job(Store&, const JobInput&) {
  throw std::runtime_error("design jobs are not available in this build yet");
}

JobCommit run_analyze_job(Store&, const JobInput&) {
  throw std::runtime_error("analyze jobs are not available in this build yet");
}

}  // namespace vvt::server
