#include "job_runner.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <tuple>

#include "clock.hpp"
#include "log.hpp"
#include "thread_priority.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/control/occ.hpp"
#include "vvt/error.hpp"

namespace vvt::server {

namespace {

// The code of a failed job (migration 0006): what kind of failure, for scripts to branch on.
const char* job_error_code(const std::exception& e) {
  if (dynamic_cast<const control::OccInfeasible*>(&e)) return "infeasible";
  if (dynamic_cast<const InaccurateSolution*>(&e)) return "inaccurate_solution";
  if (dynamic_cast<const NumericalError*>(&e)) return "numerical";
  if (dynamic_cast<const DataError*>(&e)) return "data";
  if (dynamic_cast<const InvalidArgument*>(&e) || dynamic_cast<const api::JsonError*>(&e))
    return "invalid_input";
  return "internal";
}

}  // namespace

namespace {

// The job's status and error when it was stopped from outside.
std::pair<std::string, std::string> stopped_status(const JobStopped& e) {
  switch (e.reason()) {
    case StopReason::cancelled:
      return {"cancelled", "cancelled on request"};
    case StopReason::time_limit:
      return {"failed", e.what()};
    case StopReason::shutdown:
      break;
  }
  return {"failed", std::string("interrupted: ") + e.what() +
                        "; re-run it with POST /api/v1/jobs/{id}/rerun"};
}

}  // namespace

JobRunner::JobRunner(JobRepository& jobs, Metrics& metrics, JobRunnerOptions options)
    : jobs_(jobs), metrics_(metrics), options_(options) {}

JobRunner::~JobRunner() {
  stop();
}

void JobRunner::set_executor(const std::string& kind, JobExecutor executor) {
  executors_[kind] = std::move(executor);
}

void JobRunner::recover() {
  // Ours were interrupted: this replica is only starting. The queued ones (the ids recover
  // returns) are claimed from the database by the workers once they start.
  jobs_.recover(options_.replica_id);
  heartbeat();  // other replicas' jobs whose lease has run out
}

int JobRunner::heartbeat() {
  const int failed = jobs_.heartbeat(options_.replica_id, now_unix_s(), options_.lease_s);
  if (failed > 0) log_event(LogLevel::warn, "job_leases_expired", {{"jobs", failed}});
  // A cancel sent through another replica reaches this one only through the database.
  std::vector<std::pair<std::int64_t, std::shared_ptr<JobControl>>> running;
  {
    std::lock_guard lock(mutex_);
    running.assign(active_.begin(), active_.end());
  }
  for (const auto& [id, control] : running) {
    if (const auto job = jobs_.get(id); job && job->cancel_requested) {
      control->stop(StopReason::cancelled, "cancelled on request");
    }
  }
  return failed;
}

void JobRunner::heartbeat_loop() {
  const auto period = std::chrono::milliseconds(options_.lease_s * 1000 / 3);
  std::unique_lock lock(mutex_);
  while (beating_) {
    if (wake_heartbeat_.wait_for(lock, period, [&] { return !beating_; })) break;
    lock.unlock();
    try {
      heartbeat();
    } catch (const std::exception& e) {
      // The next beat tries again; a lease lasts three periods.
      log_event(LogLevel::error, "job_heartbeat_failed", {{"error", e.what()}});
    }
    lock.lock();
  }
}

void JobRunner::start() {
  std::lock_guard lock(mutex_);
  stopping_ = false;
  shutdown_reason_.clear();
  for (int i = 0; i < options_.workers; ++i) workers_.emplace_back([this] { worker_loop(); });
  beating_ = true;
  heartbeat_ = std::thread([this] { heartbeat_loop(); });
}

void JobRunner::stop(std::chrono::milliseconds drain) {
  {
    std::unique_lock lock(mutex_);
    stopping_ = true;
    wake_.notify_all();
    const auto drained = [&] { return busy_ == 0; };
    const bool forever = drain == std::chrono::milliseconds::max();
    if (!forever && !idle_.wait_for(lock, drain, drained)) {
      shutdown_reason_ = "the server shut down while the job was running (after a drain of " +
                         std::to_string(drain.count()) + " ms)";
      for (auto& [id, control] : active_) control->stop(StopReason::shutdown, shutdown_reason_);
    }
  }
  for (auto& w : workers_) {
    if (w.joinable()) w.join();
  }
  workers_.clear();
  // The leases are renewed until the last job has ended, however long the drain.
  {
    std::lock_guard lock(mutex_);
    beating_ = false;
  }
  wake_heartbeat_.notify_all();
  if (heartbeat_.joinable()) heartbeat_.join();
}

void JobRunner::enqueue(std::int64_t job_id) {
  {
    std::lock_guard lock(mutex_);
    // More wakeups than workers would only be empty claims.
    wakeups_ = std::min(wakeups_ + 1, options_.workers);
  }
  log_event(LogLevel::debug, "job_submitted", {{"job_id", job_id}});
  wake_.notify_one();
}

bool JobRunner::cancel(std::int64_t job_id) {
  std::lock_guard lock(mutex_);
  auto it = active_.find(job_id);
  if (it == active_.end()) return false;
  it->second->stop(StopReason::cancelled, "cancelled on request");
  return true;
}

int JobRunner::queued() const {
  try {
    return static_cast<int>(jobs_.list(std::string("queued"), std::nullopt, 0, 0).total);
  } catch (const std::exception&) {
    return 0;  // /health reports the database itself
  }
}

void JobRunner::worker_loop() {
  // Numerics must not delay the HTTP threads (see thread_priority.cpp for the choice).
  worker_nice_ = lower_current_thread_priority();
  bool found = true;  // at start, claim at once: jobs may have been left queued
  bool failing = false;
  while (true) {
    {
      std::unique_lock lock(mutex_);
      if (!found) {
        wake_.wait_for(lock, std::chrono::milliseconds(options_.poll_ms),
                       [&] { return stopping_ || wakeups_ > 0; });
      }
      if (stopping_) return;
      if (wakeups_ > 0) --wakeups_;
      ++busy_;  // under the lock, so that a drain sees the claim from here on
    }
    try {
      found = run_next();
      failing = false;
    } catch (const std::exception& e) {
      // run_next records a job's failures itself; here the store failed. Logged once per streak:
      // an unreachable database would otherwise log every poll.
      if (!failing) log_event(LogLevel::error, "job_claim_failed", {{"error", e.what()}});
      failing = true;
      found = false;
    }
    {
      std::lock_guard lock(mutex_);
      --busy_;
    }
    idle_.notify_all();
  }
}

bool JobRunner::run_next() {
  const auto started = std::chrono::steady_clock::now();
  const auto claimed = jobs_.claim_next(options_.replica_id, now_unix_s() + options_.lease_s);
  if (!claimed) return false;
  const std::int64_t job_id = claimed->id;
  JobInput input;
  input.id = job_id;
  auto control = std::make_shared<JobControl>();
  {
    std::lock_guard lock(mutex_);
    active_[job_id] = control;
    ++running_;
    if (!shutdown_reason_.empty()) control->stop(StopReason::shutdown, shutdown_reason_);
  }
  // However the job ends (even when the store fails below), it leaves active_.
  struct Unregister {
    JobRunner& runner;
    std::int64_t id;
    ~Unregister() {
      std::lock_guard lock(runner.mutex_);
      runner.active_.erase(id);
      --runner.running_;
    }
  } unregister{*this, job_id};
  // A cancel recorded between the claim and the registration above found no control here; one
  // recorded later finds it. The finish checks the request again in any case.
  try {
    if (const auto job = jobs_.get(job_id); job && job->cancel_requested) {
      control->stop(StopReason::cancelled, "cancelled on request");
    }
  } catch (const std::exception&) {
  }
  input.kind = claimed->kind;
  input.request = claimed->request;
  log_event(LogLevel::info, "job_started", {{"job_id", job_id}, {"kind", input.kind}});
  control->set_time_limit(started, input.request.value("time_limit_s", options_.time_limit_s));
  input.control = control.get();
  input.set_progress = [this, job_id, control](double p) {
    control->check();
    jobs_.set_progress(job_id, p);
  };

  std::string outcome;
  std::string error_text;
  try {
    if (options_.test_hold_ms > 0)
      control->wait_for(std::chrono::milliseconds(options_.test_hold_ms));
    auto executor = executors_.find(input.kind);
    if (executor == executors_.end()) {
      throw std::runtime_error("no executor for job kind '" + input.kind + "'");
    }
    JobCommit commit = [&] {
      try {
        return executor->second(input);
      } catch (const vvt::Cancelled&) {
        control->check();  // core stopped on our callback: throws JobStopped with the reason
        throw;
      }
    }();
    control->check();
    switch (jobs_.finish(job_id, options_.replica_id, commit)) {
      case JobRepository::Finish::succeeded:
        outcome = "succeeded";
        break;
      case JobRepository::Finish::cancelled:
        outcome = "cancelled";
        break;
      case JobRepository::Finish::lease_lost:
        // The lease ran out (a stalled heartbeat) and the job was failed meanwhile: what it
        // computed was dropped rather than written over that record.
        outcome = "lease_lost";
        break;
    }
  } catch (const JobStopped& e) {
    std::tie(outcome, error_text) = stopped_status(e);
    jobs_.stopped(job_id, outcome, error_text);
  } catch (const std::exception& e) {
    outcome = "failed";
    error_text = e.what();
    jobs_.failed(job_id, error_text, job_error_code(e));
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  metrics_.record_job(input.kind, outcome, seconds);
  log_event(outcome == "failed" ? LogLevel::warn : LogLevel::info, "job_finished",
            {{"job_id", job_id},
             {"kind", input.kind},
             {"status", outcome},
             {"duration_s", seconds},
             {"error", error_text}});
  return true;
}

}  // namespace vvt::server
