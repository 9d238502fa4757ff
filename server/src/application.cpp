#include "application.hpp"

#include <chrono>

#include "app_context.hpp"
#include "idempotency.hpp"
#include "job_kinds.hpp"
#include "log.hpp"
#include "problem.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"

namespace vvt::server {

Application::Application(const ServerConfig& config, const StorageOpener& open_storage)
    : config_(config),
      storage_(open_storage(config)),
      auth_(repos().tokens, config.admin_token),
      jobs_(repos().jobs, metrics_,
            {config.workers, config.job_time_limit_s, config.test_hold_ms, config.replica_id,
             config.job_lease_s, config.job_poll_ms}),
      static_files_(config.web_root) {
  context_ = std::unique_ptr<AppContext>(
      new AppContext{config_, repos(), auth_, metrics_, jobs_, hub_, streams_});
  add_system_routes(router_, *context_);
  add_token_routes(router_, *context_);
  add_bench_routes(router_, *context_);
  add_experiment_routes(router_, *context_);
  add_model_routes(router_, *context_);
  add_model_validation_routes(router_, *context_);
  add_family_routes(router_, *context_);
  add_controller_routes(router_, *context_);
  add_job_routes(router_, *context_);
  add_agent_routes(router_, *context_);
  add_campaign_routes(router_, *context_);
  // The POSTs that create a resource a client may retry after a lost answer (idempotency.hpp).
  for (const char* pattern : {"/api/v1/jobs", "/api/v1/experiments",
                              "/api/v1/benches/{id}/experiments", "/api/v1/campaigns"}) {
    router_.accept_idempotency_key("POST", pattern);
  }
  register_job_executors(
      jobs_, repos(),
      DeployMinima{config_.deploy_min_gain_margin_db, config_.deploy_min_phase_margin_deg});
  jobs_.recover();
}

Application::~Application() {
  stop_agents();
  stop_workers();
}

void Application::stop_agents() {
  writer_.stop();
  hub_.clear();
}

void Application::start_workers() {
  jobs_.start();
}
void Application::stop_workers() {
  jobs_.stop(std::chrono::seconds(config_.drain_timeout_s));
}

void Application::resolve(const Request& head, Admission& a) {
  if (!head.target_valid) throw bad_request("the request target is not valid", "target");
  const bool api = head.path.rfind("/api/", 0) == 0 || head.path == "/metrics";
  if (!api) {
    a.route_label = "static";
    if (head.method != "GET" && head.method != "HEAD") {
      throw method_not_allowed(head.method, "GET, HEAD");
    }
    a.body_limit = kJsonBodyLimit;
    return;
  }
  auto match = router_.match(head.method, head.path);
  if (!match.route) {
    if (match.path_matched) throw method_not_allowed(head.method, match.allowed);
    throw no_route(head.path);
  }
  a.route = match.route;
  a.params = std::move(match.params);
  a.route_label = match.route->pattern;
  if (match.route->required_role != Role::none) {
    a.principal = auth_.authenticate(head.header("authorization"));
    Auth::authorize(a.principal, match.route->required_role);
  }
  a.body_limit =
      match.route->body_limit == BodyLimit::bulk ? config_.max_body_bytes : kJsonBodyLimit;
}

Response Application::error_response(const Request& request) {
  // The storage's own errors first, whichever backend threw them.
  try {
    throw;
  } catch (const std::exception& e) {
    if (const auto failure = storage_->classify(e)) return storage_error(*failure, e, request);
  } catch (...) {
  }
  try {
    throw;
  } catch (const Problem& p) {
    return problem_response(p, request);
  } catch (const api::JsonError& e) {
    return problem_response(unprocessable(e.what()), request);
  } catch (const vvt::InvalidArgument& e) {
    return problem_response(unprocessable(e.what()), request);
  } catch (const vvt::DataError& e) {
    return problem_response(unprocessable(e.what()), request);
  } catch (const vvt::InaccurateSolution& e) {
    // A distinct type: the computation ran but its result failed the accuracy check.
    return problem_response(
        Problem(422, "inaccurate-solution", "Result failed its accuracy check", e.what()), request);
  } catch (const vvt::NumericalError& e) {
    return problem_response(unprocessable(e.what()), request);
  } catch (const std::exception& e) {
    log_event(LogLevel::error, "internal_error",
              {{"request_id", request.id},
               {"method", request.method},
               {"path", request.path},
               {"error", e.what()}});
    return problem_response(Problem(500, "internal", "Internal server error", "unexpected error"),
                            request);
  }
}

Response Application::storage_error(StorageFailure failure, const std::exception& e,
                                    const Request& request) {
  switch (failure) {
    case StorageFailure::busy: {
      // Another connection holds the lock (SQLite: another process on the file) or the
      // transaction lost a conflict (PostgreSQL); nothing was written.
      Problem p(503, "database-busy", "Service Unavailable",
                "the database is locked by another connection; retry shortly");
      p.headers.emplace_back("Retry-After", "1");
      return problem_response(p, request);
    }
    case StorageFailure::unavailable: {
      log_event(LogLevel::error, "database_unavailable",
                {{"request_id", request.id}, {"path", request.path}, {"error", e.what()}});
      Problem p(503, "database-unavailable", "Service Unavailable",
                "the database cannot be reached; retry shortly");
      p.headers.emplace_back("Retry-After", "1");
      return problem_response(p, request);
    }
    case StorageFailure::conflict:
      return problem_response(conflict(std::string("conflicts with stored data: ") + e.what()),
                              request);
    case StorageFailure::error:
      break;
  }
  log_event(LogLevel::error, "database_error",
            {{"request_id", request.id},
             {"method", request.method},
             {"path", request.path},
             {"error", e.what()}});
  return problem_response(Problem(500, "internal", "Internal server error", "database error"),
                          request);
}

Admission Application::admit(const Request& head) {
  Admission a;
  a.started = std::chrono::steady_clock::now();
  try {
    resolve(head, a);
  } catch (...) {
    a.refusal = error_response(head);
    if (a.refusal->status == 401 || a.refusal->status == 403) {
      log_event(LogLevel::warn, "auth_failed",
                {{"request_id", head.id},
                 {"client", head.client},
                 {"method", head.method},
                 {"route", a.route_label},
                 {"status", a.refusal->status},
                 {"principal", a.principal.name}});
    }
    finish(head, a.route_label, a.principal.name, a.started, *a.refusal);
  }
  return a;
}

void Application::finish(const Request& request, const std::string& route_label,
                         const std::string& principal,
                         std::chrono::steady_clock::time_point started, Response& response) {
  if (request.method == "HEAD") response.body.clear();
  response.headers.emplace_back("X-Request-Id", request.id);  // problem bodies name it too
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  metrics_.record_request(route_label, request.method, response.status, seconds);
  log_event(response.status >= 500 ? LogLevel::error : LogLevel::info, "request",
            {{"request_id", request.id},
             {"client", request.client},
             {"principal", principal},
             {"method", request.method},
             {"route", route_label},
             {"status", response.status},
             {"bytes", static_cast<std::int64_t>(response.body.size())},
             {"duration_ms", seconds * 1e3}});
}

Response Application::refuse(const Request& request, const Admission& admission,
                             const Problem& problem) {
  Response response = problem_response(problem, request);
  finish(request, admission.route_label, admission.principal.name, admission.started, response);
  return response;
}

Response Application::refuse(const Request& request, const Problem& problem) {
  Response response = problem_response(problem, request);
  finish(request, "unmatched", "", std::chrono::steady_clock::now(), response);
  return response;
}

Response Application::respond(const Request& request, const Admission& admission) {
  Response response;
  try {
    if (static_cast<std::int64_t>(request.body.size()) > admission.body_limit) {
      throw body_over_limit(admission.body_limit);
    }
    if (admission.route == nullptr) {
      if (auto file = static_files_.serve(request.path)) {
        response = *file;
      } else {
        throw no_route(request.path);
      }
    } else {
      RouteContext ctx{request, admission.params, admission.principal};
      const auto run = [&] { return admission.route->handler(ctx); };
      response = admission.route->idempotency_key
                     ? respond_idempotently(repos().idempotency, IdempotencyPolicy{}, request,
                                            *admission.route, admission.principal, run)
                     : run();
    }
  } catch (...) {
    response = error_response(request);
  }
  finish(request, admission.route_label, admission.principal.name, admission.started, response);
  return response;
}

bool Application::offloaded(const Request& request) const {
  if (!request.target_valid) return false;
  const auto match = router_.match(request.method, request.path);
  return match.route != nullptr && match.route->offload;
}

Response Application::handle(const Request& request) {
  Admission admission = admit(request);
  if (admission.refusal) return std::move(*admission.refusal);
  return respond(request, admission);
}

}  // namespace vvt::server
