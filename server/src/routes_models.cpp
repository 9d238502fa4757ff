// /api/v1/models: identified models (made by identify jobs) and models entered by hand.

#include "app_context.hpp"
#include "json_input.hpp"
#include "model_records.hpp"
#include "problem.hpp"
#include "routes_common.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

// Parses through the shared Model JSON mapping so that only valid systems are stored.
json validated_model_body(const json& model, const std::string& field) {
  try {
    return api::model_to_json(api::model_from_json(model, field));
  } catch (const api::JsonError& e) {
    throw unprocessable(e.what(), field);
  } catch (const vvt::InvalidArgument& e) {
    throw unprocessable(e.what(), field);
  } catch (const vvt::NumericalError& e) {
    throw unprocessable(e.what(), field);
  }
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
    return app.store.write([&](Database& db) {
      Transaction tx(db);
      if (m.family_id) require_family(db, *m.family_id, "family_id");
      const auto id = insert_model(db, m);
      json out = select_model(db, id);
      tx.commit();
      return created_response(out, "/api/v1/models/" + std::to_string(id));
    });
  });

  router.add("GET", "/api/v1/models", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset", "family_id", "experiment_id"});
    const Page page = parse_page(ctx.request);
    const auto family_id = query_id(ctx.request, "family_id");
    const auto experiment_id = query_id(ctx.request, "experiment_id");
    return app.store.read([&](Database& db) {
      const std::string where =
          " WHERE (?1 IS NULL OR family_id = ?1) AND (?2 IS NULL OR experiment_id = ?2)";
      json items = json::array();
      auto s = db.prepare(sql_select(kModelColumns, " FROM models") + where +
                          " ORDER BY id LIMIT ?3 OFFSET ?4");
      s->bind(1, family_id).bind(2, experiment_id).bind(3, page.limit).bind(4, page.offset);
      while (s->step()) items.push_back(model_json(*s));
      auto c = db.prepare("SELECT COUNT(*) FROM models" + where);
      c->bind(1, family_id).bind(2, experiment_id);
      c->step();
      return json_response(200, page_json(std::move(items), c->int64(0), page, ctx.request));
    });
  });

  router.add("GET", "/api/v1/models/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    Response r;  // 200 application/json
    r.body = app.store.read([&](Database& db) { return select_model_text(db, id); });
    return r;
  });

  router.add("DELETE", "/api/v1/models/{id}", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    app.store.write([&](Database& db) {
      Transaction tx(db);
      select_model_body(db, id);  // 404 if absent
      try {
        db.prepare("DELETE FROM models WHERE id = ?")->bind(1, id).run();
      } catch (const DbError& e) {
        if (!e.is_foreign_key_violation()) throw;
        throw conflict("model " + std::to_string(id) +
                       " is in use (a family's nominal model or a controller's design model)");
      }
      tx.commit();
    });
    return no_content();
  });
}

}  // namespace vvt::server
