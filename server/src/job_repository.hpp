#pragma once
// Storage of jobs: submission, the lists, cancellation, and the runner's side (claim with a
// lease, heartbeat, progress, finish). A lease is a replica id and an expiry in Unix seconds;
// replicas sharing one database fail each other's jobs only when a lease has run out. An
// interface free of SQLite types; each call is one transaction.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "paged.hpp"
#include "store.hpp"

namespace vvt::server {

struct JobRecord {
  std::int64_t id = 0;
  std::string kind;    // identify | design | analyze | compare
  std::string status;  // queued | running | succeeded | failed | cancelled
  double progress = 0.0;
  nlohmann::json request;  // the submitted job JSON
  nlohmann::json result;   // null until it succeeded
  std::optional<std::string> error, error_code;
  std::optional<std::int64_t> rerun_of;
  std::string created_at;
  std::optional<std::string> started_at, finished_at;
  bool cancel_requested = false;
};

struct ClaimedJob {
  std::string kind;
  nlohmann::json request;
  std::int64_t id = 0;
};

class JobRepository {
 public:
  virtual ~JobRepository() = default;

  // A queued job with this request (its "kind" names the job's kind).
  virtual JobRecord create(const nlohmann::json& request, std::optional<std::int64_t> rerun_of) = 0;
  virtual std::optional<JobRecord> get(std::int64_t id) = 0;
  virtual Paged<JobRecord> list(const std::optional<std::string>& status,
                                const std::optional<std::string>& kind, std::int64_t limit,
                                std::int64_t offset) = 0;
  // Queued: cancelled at once. Running: the request is recorded for its runner. Finished: left.
  struct Cancel {
    enum Kind { cancelled, requested, not_found, finished } kind = cancelled;
    std::optional<JobRecord> job;  // after the change (the finished one as it is)
  };
  virtual Cancel cancel(std::int64_t id) = 0;

  // The runner's side. At start: fails the replica's own running jobs (a crash interrupted them;
  // a job without a lease predates leases) and returns the queued ids in order.
  virtual std::vector<std::int64_t> recover(const std::string& replica_id) = 0;
  // Renews the replica's leases and fails every running job whose lease has run out; returns how
  // many it failed.
  virtual int heartbeat(const std::string& replica_id, std::int64_t now_s,
                        std::int64_t lease_s) = 0;
  // queued -> running with a lease; nullopt when it is no longer queued (cancelled meanwhile).
  virtual std::optional<ClaimedJob> claim(std::int64_t id, const std::string& replica_id,
                                          std::int64_t lease_expires_at) = 0;
  // The oldest queued job -> running with a lease, atomically: of replicas (or threads) calling
  // at once each gets a different job and none waits for another's claim. nullopt: none queued.
  virtual std::optional<ClaimedJob> claim_next(const std::string& replica_id,
                                               std::int64_t lease_expires_at) = 0;
  virtual void set_progress(std::int64_t id, double progress) = 0;
  enum class Finish { succeeded, cancelled, lease_lost };
  // In one transaction: unless the lease was lost or a cancel was requested, runs commit (which
  // writes what the job made, through any repository) and stores its result as succeeded.
  virtual Finish finish(std::int64_t id, const std::string& replica_id,
                        const std::function<nlohmann::json()>& commit) = 0;
  // Ends a job stopped from outside (status cancelled or failed, with the reason).
  virtual void stopped(std::int64_t id, const std::string& status, const std::string& error) = 0;
  // Ends a job whose executor failed: failed with the code, or cancelled if that was requested.
  virtual void failed(std::int64_t id, const std::string& error, const std::string& code) = 0;
};

std::unique_ptr<JobRepository> make_sqlite_job_repository(Store& store);

}  // namespace vvt::server
