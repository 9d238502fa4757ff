#pragma once
// Runs jobs on worker threads separate from the HTTP threads. A job's life: queued -> running ->
// succeeded | failed | cancelled. Its computation runs without the store lock; what it produced
// (rows it creates) and its final status are written in one transaction, so a crash leaves either
// both or neither. A running job holds a lease (its replica and an expiry) that a heartbeat renews:
// at start a replica marks failed (re-runnable) the jobs it owned itself, which a crash
// interrupted, and, then and periodically, any replica's jobs whose lease ran out. The queue is the
// database's: an idle worker claims the oldest queued job (claim_next), whichever replica it was
// submitted to, polling every poll_ms and woken at once by a submit to its own replica. A job
// whose lease was lost does not commit. A running job can be stopped from
// outside (cancel, its time limit, the end of a shutdown's drain) through its JobControl.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "job_control.hpp"
#include "job_repository.hpp"
#include "metrics.hpp"

namespace vvt::server {

// Writes what the job produced (through the repositories), inside the job's final transaction;
// returns the result JSON (links, e.g. {"model_id": 4}).
using JobCommit = std::function<nlohmann::json()>;

struct JobInput {
  std::int64_t id = 0;
  std::string kind;
  nlohmann::json request;                    // the submitted job JSON
  std::function<void(double)> set_progress;  // checks first: throws JobStopped when stopped
  const JobControl* control = nullptr;
  // Throws JobStopped when the job has been cancelled or is past its time limit.
  void check() const {
    if (control) control->check();
  }
  // For a core computation's stop_requested option.
  std::function<bool()> stop_callback() const {
    return [c = control] { return c != nullptr && c->stop_requested(); };
  }
};

struct JobRunnerOptions {
  int workers = 2;
  int time_limit_s =
      600;               // a job's default limit; the request's time_limit_s can lower or raise it
  int test_hold_ms = 0;  // test hook: a running job first waits this long (cancellable)
  std::string replica_id = "default";  // this server among those sharing the database
  int lease_s = 30;                    // renewed every lease_s / 3
  // How often an idle worker looks for a job submitted to another replica (or left queued).
  int poll_ms = 500;
};

// Loads its inputs (briefly), computes (no lock held), and returns the commit. Throws on
// failure; the message becomes the job's error.
using JobExecutor = std::function<JobCommit(const JobInput&)>;

class JobRunner {
 public:
  JobRunner(JobRepository& jobs, Metrics& metrics, JobRunnerOptions options);
  ~JobRunner();

  void set_executor(const std::string& kind, JobExecutor executor);

  // At start, before start(): marks this replica's interrupted jobs and expired leases failed
  // (never another live replica's); the queued ones are claimed once the workers start.
  void recover();
  // Renews this replica's leases, fails the running jobs whose lease has expired and stops its own
  // jobs whose cancel was requested through another replica (the heartbeat thread's work, also
  // callable from tests). Returns how many jobs it failed.
  int heartbeat();
  void start();
  // Stops taking jobs and lets running ones finish for up to `drain`; those still running then
  // are stopped at their next check and marked failed (re-runnable). Joins the workers. Queued
  // jobs stay queued in the database and run after the next start.
  void stop(std::chrono::milliseconds drain = std::chrono::milliseconds::max());
  // Stops a job running here at its next check (the cancel route has already recorded the
  // request in the database). False when it is not running in this process.
  bool cancel(std::int64_t job_id);

  // A job was submitted here: wakes an idle worker, which claims the oldest queued job (this one
  // or an older one; the id only names it in the log).
  void enqueue(std::int64_t job_id);
  // Queued jobs in the database (all replicas'); 0 when the database does not answer.
  int queued() const;
  int running() const { return running_.load(); }
  // The nice value the workers run at (after lowering their priority at start; for tests).
  int worker_nice() const { return worker_nice_.load(); }

 private:
  void worker_loop();
  void heartbeat_loop();
  // Claims the next job and runs it; false when none was queued.
  bool run_next();

  JobRepository& jobs_;
  Metrics& metrics_;
  JobRunnerOptions options_;
  std::map<std::string, JobExecutor> executors_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable idle_;  // a job finished (for the drain)
  std::condition_variable wake_heartbeat_;
  std::map<std::int64_t, std::shared_ptr<JobControl>> active_;
  std::string shutdown_reason_;  // set when a drain ran out: jobs still starting stop at once
  int wakeups_ = 0;              // submits not yet answered by a claim
  bool stopping_ = false;
  int busy_ = 0;  // workers claiming or running (under mutex_; the drain waits for 0)
  std::atomic<int> running_{0};
  std::atomic<int> worker_nice_{0};
  std::vector<std::thread> workers_;
  std::thread heartbeat_;
  bool beating_ = false;  // under mutex_
};

}  // namespace vvt::server
