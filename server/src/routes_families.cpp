// /api/v1/families: models of one phaser at several operating points (rpm, oil pressure), with a
// nominal choice and their Bode data side by side.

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

json family_with_models(AppContext& app, std::int64_t id) {
  const FamilyRecord family = found(app.repos.families.get(id), "family", id);
  return family_json(family, app.repos.models.in_family(id, false));
}

std::int64_t read_model_id_body(const Request& request) {
  const json body = parse_json_object_body(request);
  ObjectReader in(body, "");
  const auto model_id = in.required_id("model_id");
  in.done();
  return model_id;
}

}  // namespace

void add_family_routes(Router& router, AppContext& app) {
  router.add("POST", "/api/v1/families", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const json body = parse_json_object_body(ctx.request);
    ObjectReader in(body, "");
    const std::string name = in.required_string("name", 200);
    const std::string description = in.optional_string("description", 2000).value_or("");
    in.done();
    if (name.empty()) throw unprocessable("name must not be empty", "name");
    const auto family = app.repos.families.create(name, description);
    if (!family) throw conflict("a family named '" + name + "' exists already", "name");
    return created_response(family_json(*family, {}),
                            "/api/v1/families/" + std::to_string(family->id));
  });

  router.add("GET", "/api/v1/families", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset"});
    const Page page = parse_page(ctx.request);
    const auto families = app.repos.families.list(page.limit, page.offset);
    const auto with_models = [&app](const FamilyRecord& f) {
      return family_json(f, app.repos.models.in_family(f.id, false));
    };
    return json_response(200, paged_json(families, with_models, page, ctx.request));
  });

  router.add("GET", "/api/v1/families/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    return json_response(200, family_with_models(app, id));
  });

  router.add("DELETE", "/api/v1/families/{id}", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    switch (app.repos.families.remove(id)) {
      case FamilyRepository::Remove::not_found:
        throw not_found_problem("family", id);
      case FamilyRepository::Remove::in_use:
        throw conflict("family " + std::to_string(id) + " still has models; remove them first");
      case FamilyRepository::Remove::removed:
        break;
    }
    return no_content();
  });

  // Adds a model to the family (a model belongs to at most one family).
  router.add("POST", "/api/v1/families/{id}/models", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    const auto model_id = read_model_id_body(ctx.request);
    const auto added = app.repos.families.add_model(id, model_id);
    const std::string model = "model " + std::to_string(model_id);
    switch (added.kind) {
      case FamilyRepository::AddModel::no_family:
        throw not_found_problem("family", id);
      case FamilyRepository::AddModel::no_model:
        throw missing_reference("model", model_id, "model_id");
      case FamilyRepository::AddModel::already_member:
        throw conflict(model + " is already in this family", "model_id");
      case FamilyRepository::AddModel::in_other_family:
        throw conflict(model + " belongs to family " + std::to_string(added.other_family_id),
                       "model_id");
      case FamilyRepository::AddModel::added:
        break;
    }
    return json_response(200, family_with_models(app, id));
  });

  router.add("DELETE", "/api/v1/families/{id}/models/{model_id}", Role::operator_,
             [&app](RouteContext& ctx) {
               check_query(ctx.request, {});
               const auto id = path_id(ctx);
               const auto model_id = path_id(ctx, "model_id");
               const std::string model = "model " + std::to_string(model_id);
               switch (app.repos.families.remove_model(id, model_id)) {
                 case FamilyRepository::RemoveModel::no_family:
                   throw not_found_problem("family", id);
                 case FamilyRepository::RemoveModel::not_member:
                   throw not_found(model + " is not in family " + std::to_string(id));
                 case FamilyRepository::RemoveModel::is_nominal:
                   throw conflict(model + " is the family's nominal model; choose another first",
                                  "model_id");
                 case FamilyRepository::RemoveModel::removed:
                   break;
               }
               return json_response(200, family_with_models(app, id));
             });

  router.add("PUT", "/api/v1/families/{id}/nominal", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    const auto model_id = read_model_id_body(ctx.request);
    switch (app.repos.families.set_nominal(id, model_id)) {
      case FamilyRepository::SetNominal::no_family:
        throw not_found_problem("family", id);
      case FamilyRepository::SetNominal::not_member:
        throw unprocessable(
            "model " + std::to_string(model_id) + " is not in family " + std::to_string(id),
            "model_id");
      case FamilyRepository::SetNominal::set:
        break;
    }
    return json_response(200, family_with_models(app, id));
  });

  // Bode magnitude and phase of every model in the family on one frequency grid.
  router.add_offloaded(
      "GET", "/api/v1/families/{id}/bode", Role::viewer, [&app](RouteContext& ctx) {
        check_query(ctx.request, {"f_lo_hz", "f_hi_hz", "points"});
        const auto id = path_id(ctx);
        const BodeGrid grid = parse_bode_grid(ctx.request);
        const FamilyRecord family = found(app.repos.families.get(id), "family", id);
        json curves = json::array();
        for (const ModelRecord& m : app.repos.models.in_family(id, true)) {
          const lti::StateSpace sys =
              api::model_from_json(model_body(m), "model " + std::to_string(m.id));
          if (!sys.is_siso()) continue;
          curves.push_back(bode_curve_json(sys, grid, m.id));
        }
        json out = {{"family_id", id},
                    {"nominal_model_id", optional_id_json(family.nominal_model_id)},
                    {"frequencies_hz", frequencies_hz_json(grid)},
                    {"models", curves}};
        return json_response(200, out);
      });
}

}  // namespace vvt::server
