#pragma once
// The whole server behind one call: Request in, Response out. Owns the storage (SQLite or
// PostgreSQL, storage_backend.hpp), authentication,
// metrics, job runner, router and static files. The socket listener only moves bytes; tests call
// handle() directly.

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "agent_hub.hpp"
#include "agent_session.hpp"
#include "auth.hpp"
#include "config.hpp"
#include "http_message.hpp"
#include "job_runner.hpp"
#include "metrics.hpp"
#include "problem.hpp"
#include "repositories.hpp"
#include "router.hpp"
#include "static_files.hpp"
#include "storage_backend.hpp"
#include "storage_writer.hpp"
#include "stream_hub.hpp"

namespace vvt::server {

struct AppContext;

// What the server decided from a request's header alone, before its body is read: either a
// refusal (bad target, no route, wrong method, not authenticated or not allowed) or the route,
// its captures, the caller and how large a body it accepts.
struct Admission {
  std::optional<Response> refusal;
  const Route* route = nullptr;  // null for static files
  std::map<std::string, std::string> params;
  Principal principal;
  std::string route_label = "unmatched";  // metrics label: a route pattern, "static", "unmatched"
  std::int64_t body_limit = 0;            // bytes
  std::chrono::steady_clock::time_point started;  // when admission began: the request's duration
};

class Application {
 public:
  // Opens and migrates the database (MigrationError on a newer one), marks interrupted jobs failed.
  // open_storage chooses the backend; the default opens config.db as a SQLite file.
  explicit Application(const ServerConfig& config,
                       const StorageOpener& open_storage = open_sqlite_storage);
  ~Application();

  void start_workers();
  void stop_workers();  // waits for running jobs
  // Stops the agents' storage thread and lets go of their sessions; call after the listener's
  // I/O has stopped and before it is destroyed. Idempotent.
  void stop_agents();

  // Never throws: every failure becomes a problem+json response. Same as admit() then respond().
  Response handle(const Request& request);

  // The header-time decision (the request's body is ignored). Never throws.
  Admission admit(const Request& head);
  // Answers an admitted request, its body read. Never throws.
  Response respond(const Request& request, const Admission& admission);

  // A refusal the HTTP session decides itself (a body over the route's limit, the connection caps,
  // a malformed request): answered like every other problem, with the request id, the log line
  // and the metrics. No SQL: callable on an I/O thread. Never throws.
  Response refuse(const Request& request, const Admission& admission, const Problem& problem);
  // The same before any admission (nothing of the request was read, or not understood).
  Response refuse(const Request& request, const Problem& problem);

  // True if the request's route is to run off the I/O threads (Route::offload). Cheap.
  bool offloaded(const Request& request) const;
  static bool offloaded(const Admission& admission) {
    return admission.route != nullptr && admission.route->offload;
  }

  const Router& router() const { return router_; }
  StorageBackend& storage() { return *storage_; }
  JobRunner& jobs() { return jobs_; }
  AgentHub& hub() { return hub_; }
  StreamHub& streams() { return streams_; }
  AgentServices agent_services() { return {hub_, streams_, repos().agents, writer_}; }
  Repositories& repos() { return storage_->repos(); }
  const ServerConfig& config() const { return config_; }

 private:
  // Fills `a` from the header; throws a Problem to refuse, with a.route_label already set as far
  // as the header got.
  void resolve(const Request& head, Admission& a);
  Response error_response(const Request& request);  // from the exception being handled
  Response storage_error(StorageFailure failure, const std::exception& e, const Request& request);
  // Echoes the request id (header and problem body), records the metrics and writes the log line.
  void finish(const Request& request, const std::string& route_label, const std::string& principal,
              std::chrono::steady_clock::time_point started, Response& response);

  ServerConfig config_;
  std::unique_ptr<StorageBackend> storage_;
  AgentHub hub_;
  StreamHub streams_;
  StorageWriter writer_;  // after the storage: stopped (its queue run) before the storage closes
  Auth auth_;
  Metrics metrics_;
  JobRunner jobs_;
  StaticFiles static_files_;
  std::unique_ptr<AppContext> context_;
  Router router_;
};

}  // namespace vvt::server
