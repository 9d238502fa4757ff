// GET /api/v1/models/{id}/validation: the model run in an experiment's closed loop against the
// measured output (paper Figs. 11-12; ident::validate_closed_loop), for the dashboard and scripts.

#include <cstdio>
#include <optional>
#include <string>

#include "app_context.hpp"
#include "problem.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/closed_loop_validation.hpp"

namespace vvt::server {

using nlohmann::json;

void add_model_validation_routes(Router& router, AppContext& app) {
  // Offloaded: it simulates the whole record (16k ticks for the paper's experiment).
  router.add_offloaded(
      "GET", "/api/v1/models/{id}/validation", Role::viewer, [&app](RouteContext& ctx) {
        check_query(ctx.request, {"experiment_id", "kp", "settle_s", "reference_nominal"});
        const auto id = path_id(ctx);
        const auto asked_experiment = query_id(ctx.request, "experiment_id");
        const auto asked_kp = query_number(ctx.request, "kp");
        const double settle = query_number(ctx.request, "settle_s").value_or(2.0);
        if (!(settle >= 0.0)) throw unprocessable("settle_s must be >= 0", "settle_s");
        struct Loaded {
          json body;
          StoredExperiment experiment;
        };
        Loaded in;
        in.body = model_json(found(app.repos.models.get(id), "model", id));
        std::optional<std::int64_t> experiment_id = asked_experiment;
        if (!experiment_id && in.body["experiment_id"].is_number_integer())
          experiment_id = in.body["experiment_id"].get<std::int64_t>();
        if (!experiment_id) {
          throw unprocessable("model " + std::to_string(id) +
                                  " was not identified from an experiment: give experiment_id",
                              "experiment_id");
        }
        in.experiment =
            found(app.repos.experiments.load(*experiment_id), "experiment", *experiment_id);
        const std::optional<double> kp = asked_kp ? asked_kp : in.experiment.metadata.kp;
        if (!kp) {
          throw unprocessable("experiment " + std::to_string(in.experiment.id) +
                                  " has no P gain (kp) in its metadata: give kp",
                              "kp");
        }
        const ident::MultirateRecord& record = in.experiment.record;
        const double duration = static_cast<double>(record.r.size()) * record.input_period_s;
        if (settle >= duration) {
          char text[96];
          std::snprintf(text, sizeof text, "settle_s must be shorter than the experiment (%g s)",
                        duration);
          throw unprocessable(text, "settle_s");
        }
        // The continuous form measures anywhere between ticks; a discrete model without one (no
        // real logarithm) is used as it is, on-grid experiments only.
        lti::StateSpace plant;
        try {
          plant = api::design_plant_from_json(in.body, api::DesignDomain::continuous, "model");
        } catch (const vvt::NumericalError&) {
          plant = api::design_plant_from_json(in.body, api::DesignDomain::discrete, "model");
        }
        // The reference the loop rested at before the record: given, else the plan's nominal in
        // the experiment's metadata, else its first reference.
        std::optional<double> rest = query_number(ctx.request, "reference_nominal");
        if (!rest) {
          const auto it = in.experiment.metadata.other.find("nominal_deg");
          if (it != in.experiment.metadata.other.end()) {
            try {
              rest = std::stod(it->second);
            } catch (const std::exception&) {
              rest.reset();  // not a number: the first reference, as for a CSV without it
            }
          }
        }
        const ident::ClosedLoopValidation v =
            ident::validate_closed_loop(plant, record, *kp, settle, rest);
        json out = {{"model_id", id},
                    {"reference_nominal", rest ? *rest : record.r(0)},
                    {"experiment_id", in.experiment.id},
                    {"kp", *kp},
                    {"settle_s", settle},
                    {"output_offset", v.output_offset},
                    {"nrmse", v.nrmse},
                    {"compared", v.compared},
                    {"y_time", api::vector_to_json(v.y_time)},
                    {"r", api::vector_to_json(v.r)},
                    {"y_measured", api::vector_to_json(v.y_measured)},
                    {"y_model", api::vector_to_json(v.y_model)}};
        return json_response(200, out);
      });
}

}  // namespace vvt::server
