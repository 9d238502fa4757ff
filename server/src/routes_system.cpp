// GET /api/v1/health, GET /metrics, GET /api/v1/openapi.yaml.

#include "app_context.hpp"
#include "embedded_resources.hpp"
#include "routes_common.hpp"

namespace vvt::server {

void add_system_routes(Router& router, AppContext& app) {
  router.add("GET", "/api/v1/health", Role::none, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    bool db_ok = false;
    try {
      db_ok = app.repos.status.healthy();
    } catch (const std::exception&) {
      db_ok = false;
    }
    nlohmann::json body = {
        {"status", db_ok ? "ok" : "degraded"},
        {"database", db_ok ? "ok" : "unavailable"},
        {"schema_version", app.repos.status.schema_version()},
        {"version", server_version()},
        {"jobs", {{"queued", app.jobs.queued()}, {"running", app.jobs.running()}}}};
    return json_response(db_ok ? 200 : 503, body);
  });

  router.add("GET", "/metrics", Role::none, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    Response r;
    r.content_type = "text/plain; version=0.0.4; charset=utf-8";
    r.body = app.metrics.render(app.repos.status.figures(), app.jobs.queued(), app.jobs.running());
    return r;
  });

  router.add("GET", "/api/v1/openapi.yaml", Role::none, [](RouteContext& ctx) {
    check_query(ctx.request, {});
    Response r;
    r.content_type = "application/yaml";
    r.body = std::string(embedded_openapi_yaml());
    return r;
  });
}

}  // namespace vvt::server
