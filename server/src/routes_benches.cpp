// /api/v1/benches: the test benches. An admin registers a bench, which issues its per-bench agent
// token; "live" is what its connected agent reports (routes_agents.cpp has the commands).

#include "app_context.hpp"
#include "clock.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

constexpr const char* kBenchColumns =
    "id, name, description, driver, status, operating_point, last_seen_at, created_at";

json bench_json(Statement& s) {
  return {{"id", s.int64(0)},
          {"name", s.text(1)},
          {"description", s.text(2)},
          {"driver", s.text(3)},
          {"status", s.text(4)},
          {"operating_point", stored_json(s.text(5))},
          {"last_seen_at", s.is_null(6) ? json(nullptr) : json(s.text(6))},
          {"created_at", s.text(7)}};
}

json read_operating_point(ObjectReader& parent, const std::string& key) {
  json out = json::object();
  const json* op = parent.optional_object(key);
  if (!op) return out;
  ObjectReader in(*op, parent.field(key));
  for (const char* name : {"rpm", "oil_psi", "oil_temp_c"}) {
    if (auto v = in.optional_number(name)) {
      if (std::string(name) != "oil_temp_c" && *v < 0) {
        throw unprocessable(in.field(name) + " must not be negative", in.field(name));
      }
      out[name] = *v;
    }
  }
  in.done();
  return out;
}

}  // namespace

void add_bench_routes(Router& router, AppContext& app) {
  router.add("POST", "/api/v1/benches", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const json body = parse_json_object_body(ctx.request);
    ObjectReader in(body, "");
    const std::string name = in.required_string("name", 100);
    const std::string driver = in.optional_string("driver", 20).value_or("sim");
    const std::string description = in.optional_string("description", 1000).value_or("");
    const json op = read_operating_point(in, "operating_point");
    in.done();
    if (name.empty()) throw unprocessable("name must not be empty", "name");
    if (driver != "sim" && driver != "udp" && driver != "replay" && driver != "real") {
      throw unprocessable("driver must be sim, udp, replay or real", "driver");
    }
    const std::string agent_token = generate_token_secret();
    return app.store.write([&](Database& db) {
      Transaction tx(db);  // the name check and the insert, against other writers of the file
      auto dup = db.prepare("SELECT 1 FROM benches WHERE name = ?");
      dup->bind(1, name);
      if (dup->step()) throw conflict("a bench named '" + name + "' exists already", "name");
      db.prepare(
            "INSERT INTO benches(name, description, driver, agent_token_hash, operating_point, "
            "created_at) VALUES (?, ?, ?, ?, ?, ?)")
          ->bind(1, name)
          .bind(2, description)
          .bind(3, driver)
          .bind(4, sha256_hex(agent_token))
          .bind(5, op.dump())
          .bind(6, now_iso8601())
          .run();
      const auto id = db.last_insert_rowid();
      auto s = db.prepare(sql_select(kBenchColumns, " FROM benches WHERE id = ?"));
      s->bind(1, id);
      s->step();
      json out = bench_json(*s);
      tx.commit();
      out["agent_token"] = agent_token;  // shown once; the agent presents it in its hello
      return created_response(out, "/api/v1/benches/" + std::to_string(id));
    });
  });

  router.add("GET", "/api/v1/benches", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset"});
    const Page page = parse_page(ctx.request);
    return app.store.read([&](Database& db) {
      json items = json::array();
      auto s = db.prepare(sql_select(kBenchColumns, " FROM benches ORDER BY id LIMIT ? OFFSET ?"));
      s->bind(1, page.limit).bind(2, page.offset);
      while (s->step()) {
        json bench = bench_json(*s);
        bench["live"] = app.hub.live(bench["id"].get<std::int64_t>());
        items.push_back(std::move(bench));
      }
      auto c = db.prepare("SELECT COUNT(*) FROM benches");
      c->step();
      return json_response(200, page_json(std::move(items), c->int64(0), page, ctx.request));
    });
  });

  router.add("GET", "/api/v1/benches/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    return app.store.read([&](Database& db) {
      auto s = db.prepare(sql_select(kBenchColumns, " FROM benches WHERE id = ?"));
      s->bind(1, id);
      if (!s->step()) throw not_found("bench " + std::to_string(id) + " does not exist");
      json bench = bench_json(*s);
      bench["live"] = app.hub.live(id);  // what the agent reports, if one is connected
      return json_response(200, bench);
    });
  });

  // A new agent token (the old one stops working at once; a connected agent keeps its session
  // until it reconnects). For a lost token, or a deployment that provisions benches again.
  router.add("POST", "/api/v1/benches/{id}/token", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    const std::string agent_token = generate_token_secret();
    return app.store.write([&](Database& db) {
      Transaction tx(db);
      db.prepare("UPDATE benches SET agent_token_hash = ? WHERE id = ?")
          ->bind(1, sha256_hex(agent_token))
          .bind(2, id)
          .run();
      auto s = db.prepare(sql_select(kBenchColumns, " FROM benches WHERE id = ?"));
      s->bind(1, id);
      if (!s->step()) throw not_found("bench " + std::to_string(id) + " does not exist");
      tx.commit();
      json out = bench_json(*s);
      out["agent_token"] = agent_token;
      return json_response(200, out);
    });
  });

  router.add("DELETE", "/api/v1/benches/{id}", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    app.store.write([&](Database& db) {
      Transaction tx(db);
      {
        auto s = db.prepare("SELECT 1 FROM benches WHERE id = ?");
        s->bind(1, id);
        if (!s->step()) throw not_found("bench " + std::to_string(id) + " does not exist");
      }
      auto used = db.prepare(
          "SELECT (SELECT COUNT(*) FROM experiments WHERE bench_id = ?1) + (SELECT COUNT(*) FROM "
          "deployments WHERE bench_id = ?1)");
      used->bind(1, id);
      used->step();
      if (used->int64(0) > 0) {
        throw conflict("bench " + std::to_string(id) + " has experiments or deployments");
      }
      db.prepare("DELETE FROM benches WHERE id = ?")->bind(1, id).run();
      tx.commit();
    });
    return no_content();
  });
}

}  // namespace vvt::server
