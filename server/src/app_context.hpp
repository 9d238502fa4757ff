#pragma once
// What route handlers share: the repositories, authentication, metrics, the job runner, the agent
// and stream hubs and the config.

#include <string>

#include "agent_hub.hpp"
#include "auth.hpp"
#include "config.hpp"
#include "job_runner.hpp"
#include "metrics.hpp"
#include "repositories.hpp"
#include "router.hpp"
#include "stream_hub.hpp"

namespace vvt::server {

struct AppContext {
  ServerConfig config;
  Repositories& repos;
  Auth& auth;
  Metrics& metrics;
  JobRunner& jobs;
  AgentHub& hub;
  StreamHub& streams;
};

// Route registration, one function per resource (routes_<resource>.cpp).
void add_system_routes(Router& router, AppContext& app);
void add_bench_routes(Router& router, AppContext& app);
void add_experiment_routes(Router& router, AppContext& app);
void add_model_routes(Router& router, AppContext& app);
void add_model_validation_routes(Router& router, AppContext& app);  // routes_model_validation.cpp
void add_family_routes(Router& router, AppContext& app);
void add_controller_routes(Router& router, AppContext& app);
void add_job_routes(Router& router, AppContext& app);
void add_token_routes(Router& router, AppContext& app);
void add_agent_routes(Router& router,
                      AppContext& app);  // bench commands, deployments, the agent socket
void add_campaign_routes(Router& router, AppContext& app);

}  // namespace vvt::server
