// /api/v1/campaigns (api/campaign.md): the paper's study run through the benches. The campaign
// records its steps (so a client resumes an interrupted run); its report is built by a compare
// job and read here.

#include <regex>

#include "app_context.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "routes_common.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

constexpr std::size_t kMaxStepResultBytes = 64 * 1024;
constexpr std::size_t kMaxConfigBytes = 16 * 1024;

json campaign_or_404(AppContext& app, std::int64_t id) {
  auto c = app.repos.campaigns.get(id);
  if (!c) throw not_found("campaign " + std::to_string(id) + " does not exist");
  return *c;
}

void add_links(json& c) {
  const std::string base = "/api/v1/campaigns/" + std::to_string(c["id"].get<std::int64_t>());
  c["links"] = {{"self", base}, {"report", base + "/report"}};
}

}  // namespace

void add_campaign_routes(Router& router, AppContext& app) {
  router.add("POST", "/api/v1/campaigns", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const json body = parse_json_object_body(ctx.request);
    ObjectReader in(body, "");
    const std::string name = in.required_string("name", 200);
    const json* config = in.optional_object("config");
    in.done();
    if (name.empty()) throw unprocessable("name must not be empty", "name");
    if (config && config->dump().size() > kMaxConfigBytes) {
      throw unprocessable("config is larger than 16 KiB", "config");
    }
    const auto id = app.repos.campaigns.create(name, config ? *config : json::object());
    json c = campaign_or_404(app, id);
    add_links(c);
    return created_response(c, "/api/v1/campaigns/" + std::to_string(id));
  });

  router.add("GET", "/api/v1/campaigns", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset"});
    const Page page = parse_page(ctx.request);
    json result = app.repos.campaigns.list(page.limit, page.offset);
    for (auto& c : result["items"]) add_links(c);
    return json_response(200, page_json(std::move(result["items"]),
                                        result["total"].get<std::int64_t>(), page, ctx.request));
  });

  router.add("GET", "/api/v1/campaigns/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    json c = campaign_or_404(app, path_id(ctx));
    add_links(c);
    return json_response(200, c);
  });

  router.add(
      "PUT", "/api/v1/campaigns/{id}/steps/{key}", Role::operator_, [&app](RouteContext& ctx) {
        check_query(ctx.request, {});
        const auto id = path_id(ctx);
        const std::string key = ctx.params.at("key");
        static const std::regex kKey("[a-z0-9_.:-]{1,64}");
        if (!std::regex_match(key, kKey)) {
          throw bad_request("the step key must match [a-z0-9_.:-]{1,64}", "key");
        }
        const json body = parse_json_object_body(ctx.request);
        ObjectReader in(body, "");
        const std::string status = in.required_string("status", 20);
        const json* result = in.optional_object("result");
        in.done();
        if (status != "started" && status != "done" && status != "failed") {
          throw unprocessable("status must be started, done or failed", "status");
        }
        if (result && result->dump().size() > kMaxStepResultBytes) {
          throw unprocessable("result is larger than 64 KiB", "result");
        }
        if (!app.repos.campaigns.put_step(id, key, status, result ? *result : json::object())) {
          throw not_found("campaign " + std::to_string(id) + " does not exist");
        }
        return json_response(200, campaign_or_404(app, id)["steps"][key]);
      });

  router.add("GET", "/api/v1/campaigns/{id}/report", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    (void)campaign_or_404(app, id);
    auto report = app.repos.campaigns.report(id);
    if (!report) {
      throw not_found("campaign " + std::to_string(id) +
                      " has no report yet: submit a compare job ({\"kind\": \"compare\", "
                      "\"campaign_id\": " +
                      std::to_string(id) + "})");
    }
    return json_response(200, *report);
  });
}

}  // namespace vvt::server
