// The benches' agents: the agent WebSocket, experiments commanded on a bench, stop, operating
// point, faults, and controller deployment (validated first) with its history.

#include "app_context.hpp"
#include "deploy_validation.hpp"
#include "json_input.hpp"
#include "problem.hpp"
#include "resource_json.hpp"
#include "routes_common.hpp"
#include "vvt/api/controller_json.hpp"
#include "websocket_endpoints.hpp"

namespace vvt::server {

using nlohmann::json;
namespace aa = api::agent;

namespace {

void require_bench(AppContext& app, std::int64_t id) {
  if (!app.repos.agents.bench(id)) throw not_found_problem("bench", id);
}

// The field a JsonError names: its message begins "<prefix>.<path>: " (plan_from_json) when the
// problem is one field's; otherwise the whole object, `prefix`.
std::string json_error_field(const std::string& message, const std::string& prefix) {
  const auto colon = message.find(": ");
  if (colon == std::string::npos || message.compare(0, prefix.size() + 1, prefix + ".") != 0) {
    return prefix;
  }
  const std::string path = message.substr(0, colon);
  return path.find(' ') == std::string::npos ? path : prefix;
}

Problem not_connected(std::int64_t bench_id) {
  return Problem(409, "bench-offline", "Bench not connected",
                 "bench " + std::to_string(bench_id) + " has no agent connected", "bench_id");
}

// The controller a step test runs when its plan names none: the bench's active deployment. The
// lineage ({"controller_id", "deployment_id"}) is kept with the experiment.
struct StepController {
  json body;
  json lineage;
};
StepController step_controller(AppContext& app, std::int64_t bench_id, const json& plan) {
  if (plan.contains("controller_id")) {
    if (!plan["controller_id"].is_number_integer()) {
      throw unprocessable("plan.controller_id must be an integer", "plan.controller_id");
    }
    const auto id = plan["controller_id"].get<std::int64_t>();
    return {controller_body(found(app.repos.controllers.get(id), "controller", id)),
            {{"controller_id", id}, {"deployment_id", nullptr}}};
  }
  const auto active = app.repos.agents.active_deployment(bench_id);
  if (!active) {
    throw unprocessable("plan.controller: missing, and bench " + std::to_string(bench_id) +
                            " has no deployed controller",
                        "plan.controller");
  }
  const auto d = app.repos.agents.deployment(*active);
  const auto controller_id = (*d)["controller_id"].get<std::int64_t>();
  return {
      controller_body(found(app.repos.controllers.get(controller_id), "controller", controller_id)),
      {{"controller_id", controller_id}, {"deployment_id", *active}}};
}

DeployMinima deploy_minima(const AppContext& app) {
  return {app.config.deploy_min_gain_margin_db, app.config.deploy_min_phase_margin_deg};
}

// The controller, the models it is checked on, and the pre-deploy checks on them: shared by the
// dry run and the deploy.
struct CheckedController {
  control::Controller controller;
  std::vector<ValidationModel> models;
  DeployValidation validation;
};
CheckedController check_controller(AppContext& app, std::int64_t controller_id,
                                   std::optional<std::int64_t> family_id) {
  const json body =
      controller_body(found(app.repos.controllers.get(controller_id), "controller", controller_id));
  std::vector<ValidationModel> models = load_validation_models(app.repos, controller_id, family_id);
  control::Controller controller = api::controller_from_json(body);
  DeployValidation v = validate_for_bench(controller, models, deploy_minima(app));
  return {std::move(controller), std::move(models), std::move(v)};
}

}  // namespace

void add_agent_routes(Router& router, AppContext& app) {
  // Agents authenticate with their per-bench token inside the session (AgentSession).
  router.add_websocket("/api/v1/agents/connect", Role::none, kAgentEndpoint);
  // Browsers cannot set Authorization on a WebSocket: the stream takes a single-use ticket.
  router.add_websocket("/api/v1/stream", Role::none, kStreamEndpoint);
  router.add("POST", "/api/v1/stream/tickets", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const std::string ticket = app.streams.issue_ticket(ctx.principal);
    return json_response(201, {{"ticket", ticket},
                               {"expires_in_s", StreamHub::kTicketLifetime.count()},
                               {"url", "/api/v1/stream?ticket=" + ticket}});
  });

  router.add(
      "POST", "/api/v1/benches/{id}/experiments", Role::operator_, [&app](RouteContext& ctx) {
        check_query(ctx.request, {});
        const auto bench_id = path_id(ctx);
        require_bench(app, bench_id);
        const json body = parse_json_object_body(ctx.request);
        ObjectReader in(body, "");
        json plan_json = in.required_object("plan");
        const std::string name = in.optional_string("name", 200).value_or("");
        const auto seed = in.optional_integer("seed").value_or(1);
        in.done();
        if (seed < 0) throw unprocessable("seed must not be negative", "seed");
        json lineage;
        if (plan_json.value("kind", "") == "step_test" && !plan_json.contains("controller")) {
          StepController c = step_controller(app, bench_id, plan_json);
          plan_json["controller"] = std::move(c.body);
          plan_json.erase("controller_id");
          lineage = std::move(c.lineage);
        }
        sim::ExperimentPlan plan;
        try {
          plan = aa::plan_from_json(plan_json, "plan");
        } catch (const api::JsonError& e) {
          throw unprocessable(e.what(), json_error_field(e.what(), "plan"));
        }
        if (!app.hub.connected(bench_id)) throw not_connected(bench_id);
        NewBenchExperiment e;
        e.bench_id = bench_id;
        const auto plan_name = std::string(sim::plan_name(plan));
        e.kind = plan_name == "prbs_id" ? "prbs" : plan_name == "step_test" ? "step" : "open_loop";
        e.name = name;
        if (const auto* p = std::get_if<sim::PrbsIdPlan>(&plan.kind)) e.kp = p->kp;
        e.operating_point = app.hub.operating_point(bench_id).value_or(sim::OperatingPoint{});
        e.config = {{"plan", aa::plan_to_json(plan)}, {"seed", seed}};
        if (!lineage.is_null()) e.config["lineage"] = lineage;
        // The same metadata a CSV import of this experiment would carry (jobs read it).
        api::ExperimentMetadata meta;
        meta.input_period_s = e.input_period_s;
        meta.kp = e.kp;
        meta.rpm = e.operating_point.rpm;
        meta.oil_psi = e.operating_point.oil_psi;
        meta.oil_temp_c = e.operating_point.oil_temp_c;
        meta.bench = app.repos.agents.bench(bench_id)->name;
        meta.other = {
            {"plan", plan_name}, {"seed", std::to_string(seed)}, {"u0", std::to_string(plan.u0)}};
        e.metadata = metadata_to_json(meta);
        const auto id = app.repos.agents.create_bench_experiment(e);
        if (!id) {
          throw conflict("bench " + std::to_string(bench_id) + " is running an experiment",
                         "bench_id");
        }
        if (!app.hub.send(bench_id,
                          aa::StartExperiment{*id, plan, static_cast<std::uint64_t>(seed)})) {
          app.repos.agents.fail_experiment(*id, "the bench's agent disconnected before the start");
          throw not_connected(bench_id);
        }
        json out = {{"id", *id},      {"bench_id", bench_id},     {"status", "running"},
                    {"kind", e.kind}, {"plan", e.config["plan"]}, {"seed", seed}};
        return created_response(out, "/api/v1/experiments/" + std::to_string(*id));
      });

  router.add("POST", "/api/v1/benches/{id}/stop", Role::operator_, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto bench_id = path_id(ctx);
    require_bench(app, bench_id);
    const auto running = app.repos.agents.running_experiment(bench_id);
    if (!app.hub.send(bench_id, aa::Stop{running})) throw not_connected(bench_id);
    return json_response(202, {{"bench_id", bench_id},
                               {"experiment_id", running ? json(*running) : json(nullptr)},
                               {"status", "stopping"}});
  });

  router.add(
      "POST", "/api/v1/benches/{id}/operating-point", Role::operator_, [&app](RouteContext& ctx) {
        check_query(ctx.request, {});
        const auto bench_id = path_id(ctx);
        const auto bench = app.repos.agents.bench(bench_id);
        if (!bench) throw not_found("bench " + std::to_string(bench_id) + " does not exist");
        if (bench->driver != "sim") {
          throw conflict("only simulated benches take an operating point", "driver");
        }
        const json body = parse_json_object_body(ctx.request);
        sim::OperatingPoint op;
        try {
          op = aa::operating_point_from_json(body, "operating_point");
        } catch (const api::JsonError& e) {
          throw unprocessable(e.what(), "operating_point");
        }
        if (!app.hub.send(bench_id, aa::SetOperatingPoint{op})) throw not_connected(bench_id);
        return json_response(
            202, {{"bench_id", bench_id}, {"operating_point", aa::operating_point_to_json(op)}});
      });

  router.add("GET", "/api/v1/benches/{id}/faults", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"limit", "offset"});
    const auto bench_id = path_id(ctx);
    require_bench(app, bench_id);
    const Page page = parse_page(ctx.request);
    json result = app.repos.agents.faults(bench_id, page.limit, page.offset);
    return json_response(200, page_json(std::move(result["items"]),
                                        result["total"].get<std::int64_t>(), page, ctx.request));
  });

  // The pre-deploy checks as a dry run (the campaign validates every design on the family).
  router.add_offloaded(
      "POST", "/api/v1/controllers/{id}/validate", Role::viewer, [&app](RouteContext& ctx) {
        check_query(ctx.request, {});
        const auto controller_id = path_id(ctx);
        const json body = parse_json_object_body(ctx.request);
        ObjectReader in(body, "");
        const auto family_id = in.optional_id("family_id");
        in.done();
        if (family_id) {
          if (!app.repos.families.exists(*family_id)) {
            throw missing_reference("family", *family_id, "family_id");
          }
        }
        const CheckedController checked = check_controller(app, controller_id, family_id);
        if (checked.models.empty()) {
          throw unprocessable("controller " + std::to_string(controller_id) +
                                  " has no model and no family_id was given",
                              "family_id");
        }
        const DeployValidation& v = checked.validation;
        json out = v.report;
        out["controller_id"] = controller_id;
        out["passed"] = v.passed;
        out["failure"] = v.failure;
        return json_response(200, out);
      });

  // Validation runs numerics: off the I/O threads.
  router.add_offloaded(
      "POST", "/api/v1/controllers/{id}/deploy", Role::operator_, [&app](RouteContext& ctx) {
        check_query(ctx.request, {});
        const auto controller_id = path_id(ctx);
        const json body = parse_json_object_body(ctx.request);
        ObjectReader in(body, "");
        const auto bench_id = in.required_id("bench_id");
        const auto family_id = in.optional_id("family_id");
        in.done();
        if (!app.repos.agents.bench(bench_id)) {
          throw unprocessable("bench " + std::to_string(bench_id) + " does not exist", "bench_id");
        }
        const CheckedController checked = check_controller(app, controller_id, family_id);
        const DeployValidation& v = checked.validation;
        if (!v.passed) {
          Problem p(
              422, "deploy-refused", "Controller refused",
              "not deployed: " + (v.failure.empty() ? std::string("validation failed") : v.failure),
              checked.models.empty() ? "family_id" : "controller");
          Response r = problem_response(p, ctx.request);
          json problem = json::parse(r.body);
          problem["validation"] = v.report;
          r.body = problem.dump();
          return r;
        }
        if (!app.hub.connected(bench_id)) throw not_connected(bench_id);
        const auto deployment_id =
            app.repos.agents.create_deployment(controller_id, bench_id, v.report);
        if (!app.hub.send(bench_id,
                          aa::DeployController{deployment_id, deployment_id, checked.controller})) {
          app.repos.agents.deployment_status(deployment_id, "failed", "the agent disconnected");
          throw not_connected(bench_id);
        }
        return created_response(*app.repos.agents.deployment(deployment_id),
                                "/api/v1/deployments/" + std::to_string(deployment_id));
      });

  router.add("GET", "/api/v1/deployments", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {"bench_id", "limit", "offset"});
    const Page page = parse_page(ctx.request);
    const auto bench_id = query_id(ctx.request, "bench_id");
    json result = app.repos.agents.deployments(bench_id, page.limit, page.offset);
    return json_response(200, page_json(std::move(result["items"]),
                                        result["total"].get<std::int64_t>(), page, ctx.request));
  });

  router.add("GET", "/api/v1/deployments/{id}", Role::viewer, [&app](RouteContext& ctx) {
    check_query(ctx.request, {});
    const auto id = path_id(ctx);
    const auto d = app.repos.agents.deployment(id);
    if (!d) throw not_found("deployment " + std::to_string(id) + " does not exist");
    return json_response(200, *d);
  });
}

}  // namespace vvt::server
