#include "application.hpp"

#include <chrono>
#include <iostream>

#include "app_context.hpp"
#include "database.hpp"
#include "job_kinds.hpp"
#include "problem.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/error.hpp"

namespace vvt::server {

Application::Application(const ServerConfig& config)
    : config_(config),
      store_(config.db),
      auth_(store_, config.admin_token),
      jobs_(store_, metrics_, config.workers, config.test_hold_ms),
      static_files_(config.web_root) {
  context_ = std::unique_ptr<AppContext>(new AppContext{config_, store_, auth_, metrics_, jobs_});
  add_system_routes(router_, *context_);
  add_token_routes(router_, *context_);
  add_bench_routes(router_, *context_);
  add_experiment_routes(router_, *context_);
  add_model_routes(router_, *context_);
  add_family_routes(router_, *context_);
  add_controller_routes(router_, *context_);
  add_job_routes(router_, *context_);
  register_job_executors(jobs_);
  jobs_.recover();
}

Application::~Application() {
  stop_workers();
}

void Application::start_workers() {
  jobs_.start();
}
void Application::stop_workers() {
  jobs_.stop();
}

Response Application::dispatch(const Request& request, std::string& route_label) {
  if (!request.target_valid) throw bad_request("the request target is not valid", "target");
  if (static_cast<std::int64_t>(request.body.size()) > config_.max_body_bytes) {
    throw payload_too_large("the body exceeds the limit of " +
                            std::to_string(config_.max_body_bytes >> 20) + " MiB");
  }
  const bool api = request.path.rfind("/api/", 0) == 0 || request.path == "/metrics";
  if (!api) {
    route_label = "static";
    if (request.method != "GET" && request.method != "HEAD") {
      throw method_not_allowed(request.method, "GET, HEAD");
    }
    if (auto file = static_files_.serve(request.path)) return *file;
    throw no_route(request.path);
  }
  const auto match = router_.match(request.method, request.path);
  if (!match.route) {
    if (match.path_matched) throw method_not_allowed(request.method, match.allowed);
    route_label = "unmatched";
    throw no_route(request.path);
  }
  route_label = match.route->pattern;
  RouteContext ctx{request, match.params, {}};
  if (match.route->required_role != Role::none) {
    ctx.principal = auth_.authenticate(request.header("authorization"));
    Auth::authorize(ctx.principal, match.route->required_role);
  }
  return match.route->handler(ctx);
}

bool Application::offloaded(const Request& request) const {
  if (!request.target_valid) return false;
  const auto match = router_.match(request.method, request.path);
  return match.route != nullptr && match.route->offload;
}

Response Application::handle(const Request& request) {
  const auto started = std::chrono::steady_clock::now();
  std::string route_label = "unmatched";
  Response response;
  try {
    response = dispatch(request, route_label);
  } catch (const Problem& p) {
    response = problem_response(p, request.path);
  } catch (const DbError& e) {
    if (e.is_constraint()) {
      response = problem_response(conflict(std::string("conflicts with stored data: ") + e.what()),
                                  request.path);
    } else {
      std::cerr << "vvt-server: database error on " << request.method << " " << request.path << ": "
                << e.what() << "\n";
      response = problem_response(
          Problem(500, "internal", "Internal server error", "database error"), request.path);
    }
  } catch (const api::JsonError& e) {
    response = problem_response(unprocessable(e.what()), request.path);
  } catch (const vvt::InvalidArgument& e) {
    response = problem_response(unprocessable(e.what()), request.path);
  } catch (const vvt::DataError& e) {
    response = problem_response(unprocessable(e.what()), request.path);
  } catch (const vvt::NumericalError& e) {
    response = problem_response(unprocessable(e.what()), request.path);
  } catch (const std::exception& e) {
    std::cerr << "vvt-server: error on " << request.method << " " << request.path << ": "
              << e.what() << "\n";
    response = problem_response(
        Problem(500, "internal", "Internal server error", "unexpected error"), request.path);
  }
  if (request.method == "HEAD") response.body.clear();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  metrics_.record_request(route_label, request.method, response.status, seconds);
  return response;
}

}  // namespace vvt::server
