#pragma once
// The whole server behind one call: Request in, Response out. Owns the store, authentication,
// metrics, job runner, router and static files. The socket listener only moves bytes; tests call
// handle() directly.

#include <memory>

#include "auth.hpp"
#include "config.hpp"
#include "http_message.hpp"
#include "job_runner.hpp"
#include "metrics.hpp"
#include "router.hpp"
#include "static_files.hpp"
#include "store.hpp"

namespace vvt::server {

struct AppContext;

class Application {
 public:
  // Opens and migrates the database (MigrationError on a newer one), marks interrupted jobs failed.
  explicit Application(const ServerConfig& config);
  ~Application();

  void start_workers();
  void stop_workers();  // waits for running jobs

  // Never throws: every failure becomes a problem+json response.
  Response handle(const Request& request);

  // True if the request's route is to run off the I/O threads (Route::offload). Cheap.
  bool offloaded(const Request& request) const;

  const Router& router() const { return router_; }
  Store& store() { return store_; }
  JobRunner& jobs() { return jobs_; }
  const ServerConfig& config() const { return config_; }

 private:
  Response dispatch(const Request& request, std::string& route_label);

  ServerConfig config_;
  Store store_;
  Auth auth_;
  Metrics metrics_;
  JobRunner jobs_;
  StaticFiles static_files_;
  std::unique_ptr<AppContext> context_;
  Router router_;
};

}  // namespace vvt::server
