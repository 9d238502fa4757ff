// /api/v1/benches: the test benches. An admin registers a bench, which issues its per-bench agent
// token; "live" is what its connected agent reports (routes_agents.cpp has the commands).

#include "app_context.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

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
    const auto bench =
        app.repos.benches.create({name, description, driver, op, sha256_hex(agent_token)});
    if (!bench) throw conflict("a bench named '" + name + "' exists already", "name");
    json out = bench_json(*bench);
    out["agent_token"] = agent_token;  // shown once; the agent presents it in its hello
    return created_response(out, "/api/v1/benches/" + std::to_string(bench->id));
  });

  router.add("GET", "/api/v1/benches", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset"});
    const Page page = parse_page(ctx.request);
    const auto benches = app.repos.benches.list(page.limit, page.offset);
    const auto with_live = [&app](const BenchRecord& b) {
      json bench = bench_json(b);
      bench["live"] = app.hub.live(b.id);
      return bench;
    };
    return json_response(200, paged_json(benches, with_live, page, ctx.request));
  });

  router.add("GET", "/api/v1/benches/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    json bench = bench_json(found(app.repos.benches.get(id), "bench", id));
    bench["live"] = app.hub.live(id);  // what the agent reports, if one is connected
    return json_response(200, bench);
  });

  // A new agent token (the old one stops working at once; a connected agent keeps its session
  // until it reconnects). For a lost token, or a deployment that provisions benches again.
  router.add("POST", "/api/v1/benches/{id}/token", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    const std::string agent_token = generate_token_secret();
    json out = bench_json(
        found(app.repos.benches.set_agent_token_hash(id, sha256_hex(agent_token)), "bench", id));
    out["agent_token"] = agent_token;
    return json_response(200, out);
  });

  router.add("DELETE", "/api/v1/benches/{id}", Role::admin, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    switch (app.repos.benches.remove(id)) {
      case BenchRepository::Remove::not_found:
        throw not_found_problem("bench", id);
      case BenchRepository::Remove::in_use:
        throw conflict("bench " + std::to_string(id) + " has experiments or deployments");
      case BenchRepository::Remove::removed:
        break;
    }
    return no_content();
  });
}

}  // namespace vvt::server
