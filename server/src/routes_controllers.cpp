// /api/v1/controllers: designed controllers (made by design jobs) and controllers entered by hand
// as a transfer function or a state space (continuous ones are discretised at the bench period),
// or as a complete Controller JSON. Everything is validated before it is stored; with a model_id
// the closed loop with that model must be stable.

#include <cmath>

#include "app_context.hpp"
#include "json_input.hpp"
#include "limits_input.hpp"
#include "problem.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/control/controller.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/lti/interconnect.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

lti::StateSpace transfer_function_input(const json& j) {
  ObjectReader in(j, "transfer_function");
  lti::TransferFunction tf;
  const auto num = in.required_number_array("num");
  const auto den = in.required_number_array("den");
  tf.ts = in.optional_number("ts").value_or(0.0);
  in.done();
  if (num.empty()) throw unprocessable("transfer_function.num is empty", "transfer_function.num");
  if (den.empty()) throw unprocessable("transfer_function.den is empty", "transfer_function.den");
  tf.num = Eigen::Map<const Eigen::VectorXd>(num.data(), static_cast<Eigen::Index>(num.size()));
  tf.den = Eigen::Map<const Eigen::VectorXd>(den.data(), static_cast<Eigen::Index>(den.size()));
  if (tf.ts < 0)
    throw unprocessable("transfer_function.ts must not be negative", "transfer_function.ts");
  return validated("transfer_function", [&] { return lti::to_state_space(lti::normalized(tf)); });
}

// The plant for a stability check at the controller's period.
lti::StateSpace plant_at(const lti::StateSpace& model, double ts, std::int64_t model_id) {
  if (!model.is_discrete()) return lti::c2d(model, ts);
  if (std::abs(model.ts - ts) > 1e-12 * ts) {
    throw unprocessable("model " + std::to_string(model_id) + " has period " +
                            std::to_string(model.ts) + " s but the controller " +
                            std::to_string(ts) + " s",
                        "model_id");
  }
  return model;
}

}  // namespace

void add_controller_routes(Router& router, AppContext& app) {
  router.add_offloaded(
      "POST", "/api/v1/controllers", Role::operator_, [&app](RouteContext& ctx) -> Response {
        check_query(ctx.request, {});
        const json body = parse_json_object_body(ctx.request);
        ObjectReader in(body, "");
        NewController c;
        c.name = in.optional_string("name", 200).value_or("");
        c.model_id = in.optional_id("model_id");
        const double ts = in.optional_number("ts").value_or(0.005);
        const json* tf = in.optional_object("transfer_function");
        const json* ss = in.optional_object("state_space");
        const json* full = in.optional_object("controller");
        const control::Limits limits = read_limits(in);
        in.done();
        if (ts <= 0) throw unprocessable("ts must be positive", "ts");
        if ((tf != nullptr) + (ss != nullptr) + (full != nullptr) != 1) {
          throw bad_request("give exactly one of transfer_function, state_space or controller",
                            tf || ss || full ? "controller" : "transfer_function");
        }
        control::Controller k;
        if (full) {
          k = validated("controller",
                        [&] { return api::controller_from_json(*full, "controller"); });
        } else {
          const lti::StateSpace sys =
              tf ? transfer_function_input(*tf) : validated("state_space", [&] {
                return api::model_from_json(*ss, "state_space");
              });
          const std::string field = tf ? "transfer_function" : "state_space";
          if (!sys.is_siso())
            throw unprocessable(field + " must have one input and one output", field);
          k.kind = control::ControllerKind::manual;
          k.design.variant = "manual";
          k.design.verdict = control::DesignVerdict::given;
          k.limits = limits;
          if (sys.is_discrete()) {
            k.discrete = sys;
          } else {
            k.continuous = sys;
            k.discrete =
                validated(field, [&] { return lti::c2d(sys, ts, lti::Discretization::tustin); });
          }
        }
        validated("controller", [&] {
          control::validate(k);
          return 0;
        });
        c.kind = std::string(control::to_string(k.kind));
        c.body = api::controller_to_json(k);
        // Checked outside any transaction (no lock held while it computes); a model deleted
        // meanwhile makes the insert a foreign-key conflict (409).
        if (c.model_id) {
          const auto model_record = app.repos.models.get(*c.model_id);
          if (!model_record) throw missing_reference("model", *c.model_id, "model_id");
          const auto model = api::model_from_json(model_body(*model_record), "model");
          const auto plant = plant_at(model, k.discrete.ts, *c.model_id);
          const auto loop =
              validated("model_id", [&] { return lti::unity_feedback_loop(k.discrete, plant); });
          if (!lti::is_stable(loop)) {
            throw unprocessable(
                "the closed loop of this controller with model " + std::to_string(*c.model_id) +
                    " is unstable (max |pole| = " + std::to_string(lti::spectral_bound(loop)) + ")",
                "model_id");
          }
        }
        const auto id = app.repos.controllers.insert(c);
        return created_response(
            controller_json(found(app.repos.controllers.get(id), "controller", id)),
            "/api/v1/controllers/" + std::to_string(id));
      });

  router.add("GET", "/api/v1/controllers", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset", "model_id"});
    const Page page = parse_page(ctx.request);
    const auto model_id = query_id(ctx.request, "model_id");
    const auto controllers = app.repos.controllers.list(model_id, page.limit, page.offset);
    return json_response(200, paged_json(controllers, controller_json, page, ctx.request));
  });

  router.add("GET", "/api/v1/controllers/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    return json_response(200,
                         controller_json(found(app.repos.controllers.get(id), "controller", id)));
  });

  router.add("DELETE", "/api/v1/controllers/{id}", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    switch (app.repos.controllers.remove(id)) {
      case ControllerRepository::Remove::not_found:
        throw not_found_problem("controller", id);
      case ControllerRepository::Remove::in_use:
        throw conflict("controller " + std::to_string(id) + " has deployments");
      case ControllerRepository::Remove::removed:
        break;
    }
    return no_content();
  });
}

}  // namespace vvt::server
