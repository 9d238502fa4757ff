// /api/v1/models: identified models (made by identify jobs) and models entered by hand, and the
// Bode data of one model.

#include "app_context.hpp"
#include "bode_query.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

// Parses through the shared Model JSON mapping so that only valid systems are stored.
json validated_model_body(const json& model, const std::string& field) {
  return api::model_to_json(validated(field, [&] { return api::model_from_json(model, field); }));
}

}  // namespace

void add_model_routes(Router& router, AppContext& app) {
  router.add_offloaded("POST", "/api/v1/models", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const json body = parse_json_object_body(ctx.request);
    ObjectReader in(body, "");
    NewModel m;
    m.name = in.optional_string("name", 200).value_or("");
    m.kind = in.optional_string("kind", 20).value_or("open");
    m.family_id = in.optional_id("family_id");
    if (const json* op = in.optional_object("operating_point")) {
      ObjectReader o(*op, "operating_point");
      m.rpm = o.optional_number("rpm");
      m.oil_psi = o.optional_number("oil_psi");
      m.oil_temp_c = o.optional_number("oil_temp_c");
      o.done();
    }
    const json& model = in.required_object("model");
    in.done();
    if (m.kind != "open" && m.kind != "closed") {
      throw unprocessable("kind must be open or closed", "kind");
    }
    m.body = validated_model_body(model, "model");
    const auto id = app.repos.transaction([&] {
      if (m.family_id && !app.repos.families.exists(*m.family_id)) {
        throw missing_reference("family", *m.family_id, "family_id");
      }
      return app.repos.models.insert(m);
    });
    return created_response(model_json(found(app.repos.models.get(id), "model", id)),
                            "/api/v1/models/" + std::to_string(id));
  });

  router.add("GET", "/api/v1/models", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset", "family_id", "experiment_id"});
    const Page page = parse_page(ctx.request);
    const auto family_id = query_id(ctx.request, "family_id");
    const auto experiment_id = query_id(ctx.request, "experiment_id");
    const auto models = app.repos.models.list(family_id, experiment_id, page.limit, page.offset);
    return json_response(200, paged_json(models, model_json, page, ctx.request));
  });

  router.add("GET", "/api/v1/models/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    Response r;  // 200 application/json
    r.body = model_text(found(app.repos.models.get(id), "model", id));
    return r;
  });

  // The stored model as it is (an identified model is discrete), or with domain=continuous its
  // continuous form (the one the paper's designs use), as in a design job's params.domain.
  router.add_offloaded("GET", "/api/v1/models/{id}/bode", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"f_lo_hz", "f_hi_hz", "points", "domain"});
    const auto id = path_id(ctx);
    const BodeGrid grid = parse_bode_grid(ctx.request);
    std::optional<api::DesignDomain> domain;
    if (const auto d = query_choice(ctx.request, "domain", {"discrete", "continuous"})) {
      domain = api::design_domain_from_string(*d);
    }
    const ModelRecord m = found(app.repos.models.get(id), "model", id);
    const json body = model_body(m);
    const lti::StateSpace sys = validated("domain", [&] {
      return domain ? api::design_plant_from_json(body, *domain, "model")
                    : api::model_from_json(body, "model");
    });
    if (!sys.is_siso()) throw unprocessable("model " + std::to_string(id) + " is not SISO");
    json out = bode_curve_json(sys, grid, id);
    out["frequencies_hz"] = frequencies_hz_json(grid);
    out["domain"] = sys.is_discrete() ? "discrete" : "continuous";
    out["operating_point"] = model_json(m)["operating_point"];
    return json_response(200, out);
  });

  router.add("DELETE", "/api/v1/models/{id}", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    switch (app.repos.models.remove(id)) {
      case ModelRepository::Remove::not_found:
        throw not_found_problem("model", id);
      case ModelRepository::Remove::in_use:
        throw conflict("model " + std::to_string(id) +
                       " is in use (a family's nominal model or a controller's design model)");
      case ModelRepository::Remove::removed:
        break;
    }
    return no_content();
  });
}

}  // namespace vvt::server
