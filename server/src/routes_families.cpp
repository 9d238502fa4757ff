// /api/v1/families: models of one phaser at several operating points (rpm, oil pressure), with a
// nominal choice and their Bode data side by side.

#include <cmath>
#include <numbers>

#include "app_context.hpp"
#include "clock.hpp"
#include "json_input.hpp"
#include "model_records.hpp"
#include "problem.hpp"
#include "routes_common.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/bode.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

json family_json(Database& db, std::int64_t id) {
  json out;
  {
    auto s = db.prepare(
        "SELECT id, name, description, nominal_model_id, created_at FROM families WHERE id = ?");
    s->bind(1, id);
    if (!s->step()) throw not_found("family " + std::to_string(id) + " does not exist");
    out = {{"id", s->int64(0)},
           {"name", s->text(1)},
           {"description", s->text(2)},
           {"nominal_model_id", optional_id_json(s->optional_int64(3))},
           {"created_at", s->text(4)}};
  }
  json models = json::array();
  auto m = db.prepare(
      "SELECT id, name, rpm, oil_psi, oil_temp_c FROM models WHERE family_id = ? ORDER BY rpm, "
      "oil_psi, id");
  m->bind(1, id);
  while (m->step()) {
    models.push_back({{"id", m->int64(0)},
                      {"name", m->text(1)},
                      {"operating_point",
                       {{"rpm", optional_number_json(m->optional_real(2))},
                        {"oil_psi", optional_number_json(m->optional_real(3))},
                        {"oil_temp_c", optional_number_json(m->optional_real(4))}}}});
  }
  out["models"] = std::move(models);
  out["links"] = {{"bode", "/api/v1/families/" + std::to_string(id) + "/bode"}};
  return out;
}

void require_family_exists(Database& db, std::int64_t id) {
  auto s = db.prepare("SELECT 1 FROM families WHERE id = ?");
  s->bind(1, id);
  if (!s->step()) throw not_found("family " + std::to_string(id) + " does not exist");
}

std::int64_t read_model_id_body(const Request& request) {
  const json body = parse_json_object_body(request);
  ObjectReader in(body, "");
  const auto model_id = in.required_id("model_id");
  in.done();
  return model_id;
}

// Runs `change` on an existing family inside one transaction; answers with the changed family.
template <class Change>
Response change_family(AppContext& app, std::int64_t id, Change&& change) {
  return app.store.write([&](Database& db) {
    Transaction tx(db);
    require_family_exists(db, id);
    change(db);
    json out = family_json(db, id);
    tx.commit();
    return json_response(200, out);
  });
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
    return app.store.write([&](Database& db) {
      Transaction tx(db);
      auto dup = db.prepare("SELECT 1 FROM families WHERE name = ?");
      dup->bind(1, name);
      if (dup->step()) throw conflict("a family named '" + name + "' exists already", "name");
      db.prepare("INSERT INTO families(name, description, created_at) VALUES (?, ?, ?)")
          ->bind(1, name)
          .bind(2, description)
          .bind(3, now_iso8601())
          .run();
      const auto id = db.last_insert_rowid();
      json out = family_json(db, id);
      tx.commit();
      return created_response(out, "/api/v1/families/" + std::to_string(id));
    });
  });

  router.add("GET", "/api/v1/families", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset"});
    const Page page = parse_page(ctx.request);
    return app.store.read([&](Database& db) {
      std::vector<std::int64_t> ids;
      auto s = db.prepare("SELECT id FROM families ORDER BY id LIMIT ? OFFSET ?");
      s->bind(1, page.limit).bind(2, page.offset);
      while (s->step()) ids.push_back(s->int64(0));
      json items = json::array();
      for (auto id : ids) items.push_back(family_json(db, id));
      auto c = db.prepare("SELECT COUNT(*) FROM families");
      c->step();
      return json_response(200, page_json(std::move(items), c->int64(0), page, ctx.request));
    });
  });

  router.add("GET", "/api/v1/families/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    return json_response(200, app.store.read([&](Database& db) { return family_json(db, id); }));
  });

  router.add("DELETE", "/api/v1/families/{id}", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    app.store.write([&](Database& db) {
      Transaction tx(db);
      require_family_exists(db, id);
      auto c = db.prepare("SELECT COUNT(*) FROM models WHERE family_id = ?");
      c->bind(1, id);
      c->step();
      if (c->int64(0) > 0) {
        throw conflict("family " + std::to_string(id) + " still has models; remove them first");
      }
      db.prepare("DELETE FROM families WHERE id = ?")->bind(1, id).run();
      tx.commit();
    });
    return no_content();
  });

  // Adds a model to the family (a model belongs to at most one family).
  router.add("POST", "/api/v1/families/{id}/models", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    const auto model_id = read_model_id_body(ctx.request);
    return change_family(app, id, [&](Database& db) {
      auto m = db.prepare("SELECT family_id FROM models WHERE id = ?");
      m->bind(1, model_id);
      if (!m->step()) {
        throw unprocessable("model " + std::to_string(model_id) + " does not exist", "model_id");
      }
      if (!m->is_null(0)) {
        if (m->int64(0) == id) {
          throw conflict("model " + std::to_string(model_id) + " is already in this family",
                         "model_id");
        }
        throw conflict("model " + std::to_string(model_id) + " belongs to family " +
                           std::to_string(m->int64(0)),
                       "model_id");
      }
      db.prepare("UPDATE models SET family_id = ? WHERE id = ?")
          ->bind(1, id)
          .bind(2, model_id)
          .run();
    });
  });

  router.add(
      "DELETE", "/api/v1/families/{id}/models/{model_id}", Role::operator_,
      [&app](RouteContext& ctx) {
        check_query(ctx.request, {});
        const auto id = path_id(ctx);
        const auto model_id = path_id(ctx, "model_id");
        return change_family(app, id, [&](Database& db) {
          auto m = db.prepare("SELECT 1 FROM models WHERE id = ? AND family_id = ?");
          m->bind(1, model_id).bind(2, id);
          if (!m->step()) {
            throw not_found("model " + std::to_string(model_id) + " is not in family " +
                            std::to_string(id));
          }
          auto n = db.prepare("SELECT nominal_model_id FROM families WHERE id = ?");
          n->bind(1, id);
          if (n->step() && !n->is_null(0) && n->int64(0) == model_id) {
            throw conflict("model " + std::to_string(model_id) +
                               " is the family's nominal model; choose another first",
                           "model_id");
          }
          db.prepare("UPDATE models SET family_id = NULL WHERE id = ?")->bind(1, model_id).run();
        });
      });

  router.add("PUT", "/api/v1/families/{id}/nominal", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    const auto model_id = read_model_id_body(ctx.request);
    return change_family(app, id, [&](Database& db) {
      auto m = db.prepare("SELECT 1 FROM models WHERE id = ? AND family_id = ?");
      m->bind(1, model_id).bind(2, id);
      if (!m->step()) {
        throw unprocessable(
            "model " + std::to_string(model_id) + " is not in family " + std::to_string(id),
            "model_id");
      }
      db.prepare("UPDATE families SET nominal_model_id = ? WHERE id = ?")
          ->bind(1, model_id)
          .bind(2, id)
          .run();
    });
  });

  // Bode magnitude and phase of every model in the family on one frequency grid.
  router.add_offloaded(
      "GET", "/api/v1/families/{id}/bode", Role::viewer, [&app](RouteContext& ctx) {
        check_query(ctx.request, {"f_lo_hz", "f_hi_hz", "points"});
        const auto id = path_id(ctx);
        const double f_lo = query_number(ctx.request, "f_lo_hz").value_or(0.1);
        const double f_hi = query_number(ctx.request, "f_hi_hz").value_or(50.0);
        const double points_d = query_number(ctx.request, "points").value_or(200);
        if (f_lo <= 0) throw unprocessable("f_lo_hz must be positive", "f_lo_hz");
        if (f_hi <= f_lo) throw unprocessable("f_hi_hz must exceed f_lo_hz", "f_hi_hz");
        if (points_d < 2 || points_d > 5000 || points_d != std::floor(points_d)) {
          throw unprocessable("points must be an integer in [2, 5000]", "points");
        }
        const int points = static_cast<int>(points_d);
        std::vector<std::pair<std::int64_t, json>> bodies;
        json family = app.store.read([&](Database& db) {
          json f = family_json(db, id);
          for (const auto& m : f["models"]) {
            const auto model_id = m["id"].get<std::int64_t>();
            bodies.emplace_back(model_id, select_model_body(db, model_id));
          }
          return f;
        });
        const std::vector<double> omega = lti::log_frequencies_rad(f_lo, f_hi, points);
        json frequencies = json::array();
        for (double w : omega) frequencies.push_back(w / (2 * std::numbers::pi));
        json curves = json::array();
        for (const auto& [model_id, body] : bodies) {
          const lti::StateSpace sys =
              api::model_from_json(body, "model " + std::to_string(model_id));
          if (!sys.is_siso()) continue;
          if (sys.is_discrete() && f_hi > 0.5 / sys.ts) {
            throw unprocessable(
                "f_hi_hz is above the Nyquist frequency of model " + std::to_string(model_id),
                "f_hi_hz");
          }
          const lti::Bode b = lti::bode_siso(sys, omega);
          const json magnitude = std::vector<double>(b.magnitude_db.begin(), b.magnitude_db.end());
          const json phase = std::vector<double>(b.phase_deg.begin(), b.phase_deg.end());
          curves.push_back(
              {{"model_id", model_id}, {"magnitude_db", magnitude}, {"phase_deg", phase}});
        }
        json out = {{"family_id", id},
                    {"nominal_model_id", family["nominal_model_id"]},
                    {"frequencies_hz", frequencies},
                    {"models", curves}};
        return json_response(200, out);
      });
}

}  // namespace vvt::server
