#include "job_runner.hpp"

#include <chrono>
#include <exception>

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

JobRunner::JobRunner(Store& store, Metrics& metrics, JobRunnerOptions options)
    : store_(store), metrics_(metrics), options_(options) {}

JobRunner::~JobRunner() {
  stop();
}

void JobRunner::set_executor(const std::string& kind, JobExecutor executor) {
  executors_[kind] = std::move(executor);
}

void JobRunner::recover() {
  std::vector<std::int64_t> queued;
  store_.write([&](Database& db) {
    Transaction tx(db);
    // Ours were interrupted (this replica is only starting); a job without a lease predates them.
    db.prepare(
          "UPDATE jobs SET status = 'failed', finished_at = ?1, error = 'interrupted: the server "
          "stopped while the job was running; re-run it with POST /api/v1/jobs/{id}/rerun' "
          "WHERE status = 'running' AND (lease_owner IS NULL OR lease_owner = ?2)")
        ->bind(1, now_iso8601())
        .bind(2, options_.replica_id)
        .run();
    tx.commit();
    auto s = db.prepare("SELECT id FROM jobs WHERE status = 'queued' ORDER BY id");
    while (s->step()) queued.push_back(s->int64(0));
  });
  heartbeat();  // other replicas' jobs whose lease has run out
  std::lock_guard lock(mutex_);
  for (auto id : queued) queue_.push_back(id);
}

int JobRunner::heartbeat() {
  return store_.write([&](Database& db) {
    const std::int64_t now = now_unix_s();
    Transaction tx(db);
    db.prepare(
          "UPDATE jobs SET lease_expires_at = ?1 WHERE status = 'running' AND lease_owner = ?2")
        ->bind(1, now + options_.lease_s)
        .bind(2, options_.replica_id)
        .run();
    db.prepare(
          "UPDATE jobs SET status = 'failed', finished_at = ?1, error = 'interrupted: the server "
          "replica ' || lease_owner || ' running the job stopped renewing its lease; re-run it "
          "with POST /api/v1/jobs/{id}/rerun' WHERE status = 'running' AND lease_expires_at < ?2")
        ->bind(1, now_iso8601())
        .bind(2, now)
        .run();
    const int failed = db.changes();
    tx.commit();
    if (failed > 0) log_event(LogLevel::warn, "job_leases_expired", {{"jobs", failed}});
    return failed;
  });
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
    const auto drained = [&] { return running_.load() == 0; };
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
    queue_.push_back(job_id);
  }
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
  std::lock_guard lock(mutex_);
  return static_cast<int>(queue_.size());
}

void JobRunner::worker_loop() {
  // Numerics must not delay the HTTP threads (see thread_priority.cpp for the choice).
  worker_nice_ = lower_current_thread_priority();
  while (true) {
    std::int64_t id = 0;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
      ++running_;  // under the lock, so that a drain sees the job from here on
    }
    try {
      run_job(id);
    } catch (const std::exception&) {
      // run_job records failures itself; reaching here means the store failed too.
    }
    {
      std::lock_guard lock(mutex_);
      --running_;
    }
    idle_.notify_all();
  }
}

void JobRunner::run_job(std::int64_t job_id) {
  const auto started = std::chrono::steady_clock::now();
  JobInput input;
  input.id = job_id;
  // Registered before the claim: a cancel that sees the job running in the database must find
  // its control here (registered after, a cancel in between was only honoured at the end).
  auto control = std::make_shared<JobControl>();
  {
    std::lock_guard lock(mutex_);
    active_[job_id] = control;
    if (!shutdown_reason_.empty()) control->stop(StopReason::shutdown, shutdown_reason_);
  }
  // However the job ends (even when the store fails below), it leaves active_.
  struct Unregister {
    JobRunner& runner;
    std::int64_t id;
    ~Unregister() {
      std::lock_guard lock(runner.mutex_);
      runner.active_.erase(id);
    }
  } unregister{*this, job_id};
  const bool claimed = store_.write([&](Database& db) {
    db.prepare(
          "UPDATE jobs SET status = 'running', started_at = ?1, progress = 0.05, lease_owner = ?2, "
          "lease_expires_at = ?3 WHERE id = ?4 AND status = 'queued'")
        ->bind(1, now_iso8601())
        .bind(2, options_.replica_id)
        .bind(3, now_unix_s() + options_.lease_s)
        .bind(4, job_id)
        .run();
    if (db.changes() == 0) return false;  // cancelled while queued
    auto s = db.prepare("SELECT kind, request FROM jobs WHERE id = ?");
    s->bind(1, job_id);
    if (!s->step()) return false;
    input.kind = s->text(0);
    input.request = nlohmann::json::parse(s->text(1));
    return true;
  });
  if (!claimed) return;
  log_event(LogLevel::info, "job_started", {{"job_id", job_id}, {"kind", input.kind}});
  control->set_time_limit(started, input.request.value("time_limit_s", options_.time_limit_s));
  input.control = control.get();
  input.set_progress = [this, job_id, control](double p) {
    control->check();
    store_.write([&](Database& db) {
      db.prepare("UPDATE jobs SET progress = ? WHERE id = ? AND status = 'running'")
          ->bind(1, p)
          .bind(2, job_id)
          .run();
    });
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
        return executor->second(store_, input);
      } catch (const vvt::Cancelled&) {
        control->check();  // core stopped on our callback: throws JobStopped with the reason
        throw;
      }
    }();
    control->check();
    outcome = store_.write([&](Database& db) {
      Transaction tx(db);
      auto c = db.prepare("SELECT cancel_requested, status, lease_owner FROM jobs WHERE id = ?");
      c->bind(1, job_id);
      if (!c->step() || c->text(1) != "running" || c->optional_text(2) != options_.replica_id) {
        // The lease ran out (a stalled heartbeat) and the job was failed meanwhile: what it
        // computed is dropped rather than written over that record.
        return std::string("lease_lost");
      }
      const bool cancel = c->int64(0) != 0;
      if (cancel) {
        db.prepare(
              "UPDATE jobs SET status = 'cancelled', finished_at = ?, error = 'cancelled on "
              "request' WHERE id = ?")
            ->bind(1, now_iso8601())
            .bind(2, job_id)
            .run();
        tx.commit();
        return std::string("cancelled");
      }
      const nlohmann::json result = commit(db);
      db.prepare(
            "UPDATE jobs SET status = 'succeeded', progress = 1, result = ?, finished_at = ? "
            "WHERE id = ?")
          ->bind(1, result.dump())
          .bind(2, now_iso8601())
          .bind(3, job_id)
          .run();
      tx.commit();
      return std::string("succeeded");
    });
  } catch (const JobStopped& e) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
    const std::pair<std::string, std::string> stopped = stopped_status(e);
    outcome = stopped.first;
    error_text = stopped.second;
    store_.write([&](Database& db) {
      db.prepare("UPDATE jobs SET status = ?, error = ?, finished_at = ? WHERE id = ?")
          ->bind(1, stopped.first)
          .bind(2, stopped.second)
          .bind(3, now_iso8601())
          .bind(4, job_id)
          .run();
    });
  } catch (const std::exception& e) {
    outcome = "failed";
    const std::string message = e.what();
    error_text = message;
    const char* code = job_error_code(e);
    store_.write([&](Database& db) {
      db.prepare(
            "UPDATE jobs SET status = CASE cancel_requested WHEN 0 THEN 'failed' ELSE "
            "'cancelled' END, error = ?, error_code = CASE cancel_requested WHEN 0 THEN ? ELSE "
            "NULL END, finished_at = ? WHERE id = ?")
          ->bind(1, message)
          .bind(2, std::string(code))
          .bind(3, now_iso8601())
          .bind(4, job_id)
          .run();
    });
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
}

}  // namespace vvt::server
