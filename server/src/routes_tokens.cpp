// /api/v1/tokens: create (the secret is shown once), list, revoke. Admin only.

#include "app_context.hpp"
#include "clock.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

json token_json(Statement& s) {
  // columns: id, name, role, created_at, revoked_at
  return {{"id", s.int64(0)},
          {"name", s.text(1)},
          {"role", s.text(2)},
          {"created_at", s.text(3)},
          {"revoked_at", s.is_null(4) ? json(nullptr) : json(s.text(4))}};
}

}  // namespace

void add_token_routes(Router& router, AppContext& app) {
  router.add("POST", "/api/v1/tokens", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const json body = parse_json_object_body(ctx.request);
    ObjectReader in(body, "");
    const std::string name = in.required_string("name", 100);
    const std::string role = in.required_string("role", 20);
    in.done();
    if (name.empty()) throw unprocessable("name must not be empty", "name");
    if (role_from_name(role) == Role::none) {
      throw unprocessable("role must be viewer, operator or admin", "role");
    }
    const std::string secret = generate_token_secret();
    const std::string created = now_iso8601();
    const auto id = app.store.write([&](Database& db) {
      db.prepare("INSERT INTO tokens(name, role, hash, created_at) VALUES (?, ?, ?, ?)")
          ->bind(1, name)
          .bind(2, role)
          .bind(3, sha256_hex(secret))
          .bind(4, created)
          .run();
      return db.last_insert_rowid();
    });
    json out = {{"id", id},
                {"name", name},
                {"role", role},
                {"created_at", created},
                {"revoked_at", nullptr},
                {"token", secret}};
    return created_response(out, "/api/v1/tokens/" + std::to_string(id));
  });

  router.add("GET", "/api/v1/whoami", Role::viewer, [](RouteContext& ctx) {
    check_query(ctx.request, {});
    return json_response(200, {{"token_id", ctx.principal.token_id},
                               {"name", ctx.principal.name},
                               {"role", role_name(ctx.principal.role)}});
  });

  router.add("GET", "/api/v1/tokens", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset"});
    const Page page = parse_page(ctx.request);
    return app.store.read([&](Database& db) {
      json items = json::array();
      auto s = db.prepare(
          "SELECT id, name, role, created_at, revoked_at FROM tokens ORDER BY id LIMIT ? OFFSET ?");
      s->bind(1, page.limit).bind(2, page.offset);
      while (s->step()) items.push_back(token_json(*s));
      auto c = db.prepare("SELECT COUNT(*) FROM tokens");
      c->step();
      return json_response(200, page_json(std::move(items), c->int64(0), page, ctx.request));
    });
  });

  router.add("GET", "/api/v1/tokens/{id}", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    return app.store.read([&](Database& db) {
      auto s = db.prepare("SELECT id, name, role, created_at, revoked_at FROM tokens WHERE id = ?");
      s->bind(1, id);
      if (!s->step()) throw not_found("token " + std::to_string(id) + " does not exist");
      return json_response(200, token_json(*s));
    });
  });

  router.add("DELETE", "/api/v1/tokens/{id}", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    app.store.write([&](Database& db) {
      Transaction tx(db);
      auto s = db.prepare("SELECT revoked_at FROM tokens WHERE id = ?");
      s->bind(1, id);
      if (!s->step()) throw not_found("token " + std::to_string(id) + " does not exist");
      if (!s->is_null(0)) throw conflict("token " + std::to_string(id) + " is already revoked");
      db.prepare("UPDATE tokens SET revoked_at = ? WHERE id = ?")
          ->bind(1, now_iso8601())
          .bind(2, id)
          .run();
      tx.commit();
    });
    app.auth.forget_cached_tokens();
    return no_content();
  });
}

}  // namespace vvt::server
