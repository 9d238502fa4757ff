#include "pg/pg_job_repository.hpp"

#include "clock.hpp"

namespace vvt::server::pg {

using nlohmann::json;

namespace {

constexpr const char* kPgJobColumns =
    "id, kind, status, progress, request, result, error, rerun_of, created_at, started_at, "
    "finished_at, cancel_requested, error_code";

JobRecord pg_job_row(const PgResult& r, int i) {
  JobRecord j;
  j.id = r.int64(i, 0);
  j.kind = r.text(i, 1);
  j.status = r.text(i, 2);
  j.progress = r.real(i, 3);
  j.request = json::parse(r.text(i, 4));
  j.result = r.is_null(i, 5) ? json(nullptr) : json::parse(r.text(i, 5));
  j.error = r.optional_text(i, 6);
  j.rerun_of = r.optional_int64(i, 7);
  j.created_at = r.text(i, 8);
  j.started_at = r.optional_text(i, 9);
  j.finished_at = r.optional_text(i, 10);
  j.cancel_requested = r.boolean(i, 11);
  j.error_code = r.optional_text(i, 12);
  return j;
}

std::optional<JobRecord> pg_select_job(PgConnection& c, std::int64_t id, bool for_update) {
  auto r = c.query_with(std::string("SELECT ") + kPgJobColumns + " FROM jobs WHERE id = $1" +
                            (for_update ? " FOR UPDATE" : ""),
                        id);
  if (r.rows() == 0) return std::nullopt;
  return pg_job_row(r, 0);
}

class PgJobRepository final : public JobRepository {
 public:
  explicit PgJobRepository(PgPool& pool) : pool_(pool) {}

  JobRecord create(const json& request, std::optional<std::int64_t> rerun_of) override {
    return pool_.transaction([&](PgConnection& c) {
      auto r = c.query_with(
          std::string("INSERT INTO jobs(kind, status, request, rerun_of, created_at) VALUES ($1, "
                      "'queued', $2, $3, $4) RETURNING ") +
              kPgJobColumns,
          request.at("kind").get<std::string>(), request.dump(), rerun_of, now_iso8601());
      return pg_job_row(r, 0);
    });
  }

  std::optional<JobRecord> get(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) { return pg_select_job(c, id, false); });
  }

  Paged<JobRecord> list(const std::optional<std::string>& status,
                        const std::optional<std::string>& kind, std::int64_t limit,
                        std::int64_t offset) override {
    static constexpr const char* kWhere =
        " FROM jobs WHERE ($1::text IS NULL OR status = $1) AND ($2::text IS NULL OR kind = $2)";
    return pool_.transaction([&](PgConnection& c) {
      Paged<JobRecord> page;
      auto r = c.query_with(
          std::string("SELECT ") + kPgJobColumns + kWhere + " ORDER BY id LIMIT $3 OFFSET $4",
          status, kind, limit, offset);
      for (int i = 0; i < r.rows(); ++i) page.items.push_back(pg_job_row(r, i));
      page.total = c.query_with(std::string("SELECT count(*)") + kWhere, status, kind).int64(0, 0);
      return page;
    });
  }

  Cancel cancel(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) {
      auto job = pg_select_job(c, id, true);
      if (!job) return Cancel{Cancel::not_found, std::nullopt};
      Cancel::Kind kind = Cancel::finished;
      if (job->status == "queued") {
        c.query_with(
            "UPDATE jobs SET status = 'cancelled', cancel_requested = true, finished_at = $1, "
            "error = 'cancelled on request' WHERE id = $2",
            now_iso8601(), id);
        kind = Cancel::cancelled;
      } else if (job->status == "running") {
        c.query_with("UPDATE jobs SET cancel_requested = true WHERE id = $1", id);
        kind = Cancel::requested;
      } else {
        return Cancel{Cancel::finished, std::move(job)};
      }
      return Cancel{kind, pg_select_job(c, id, false)};
    });
  }

  std::vector<std::int64_t> recover(const std::string& replica_id) override {
    return pool_.transaction([&](PgConnection& c) {
      // A job without a lease predates leases.
      c.query_with(
          "UPDATE jobs SET status = 'failed', finished_at = $1, error = 'interrupted: the server "
          "stopped while the job was running; re-run it with POST /api/v1/jobs/{id}/rerun' "
          "WHERE status = 'running' AND (lease_owner IS NULL OR lease_owner = $2)",
          now_iso8601(), replica_id);
      std::vector<std::int64_t> queued;
      auto r = c.query("SELECT id FROM jobs WHERE status = 'queued' ORDER BY id");
      for (int i = 0; i < r.rows(); ++i) queued.push_back(r.int64(i, 0));
      return queued;
    });
  }

  int heartbeat(const std::string& replica_id, std::int64_t now_s, std::int64_t lease_s) override {
    return pool_.transaction([&](PgConnection& c) {
      c.query_with(
          "UPDATE jobs SET lease_expires_at = $1 WHERE status = 'running' AND lease_owner = $2",
          now_s + lease_s, replica_id);
      return static_cast<int>(
          c.query_with(
               "UPDATE jobs SET status = 'failed', finished_at = $1, error = 'interrupted: the "
               "server replica ' || lease_owner || ' running the job stopped renewing its lease; "
               "re-run it with POST /api/v1/jobs/{id}/rerun' WHERE status = 'running' AND "
               "lease_expires_at < $2",
               now_iso8601(), now_s)
              .affected());
    });
  }

  std::optional<ClaimedJob> claim(std::int64_t id, const std::string& replica_id,
                                  std::int64_t lease_expires_at) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<ClaimedJob> {
      // A row another replica is claiming right now is skipped, not waited for: it gets it.
      auto r = c.query_with(
          "WITH j AS (SELECT id FROM jobs WHERE id = $4 AND status = 'queued' FOR UPDATE SKIP "
          "LOCKED) UPDATE jobs SET status = 'running', started_at = $1, progress = 0.05, "
          "lease_owner = $2, lease_expires_at = $3 FROM j WHERE jobs.id = j.id RETURNING "
          "jobs.kind, jobs.request",
          now_iso8601(), replica_id, lease_expires_at, id);
      if (r.rows() == 0) return std::nullopt;  // cancelled while queued, or another replica's
      return ClaimedJob{r.text(0, 0), json::parse(r.text(0, 1)), id};
    });
  }

  std::optional<ClaimedJob> claim_next(const std::string& replica_id,
                                       std::int64_t lease_expires_at) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<ClaimedJob> {
      // Rows other replicas are claiming are skipped: each gets the oldest one nobody holds.
      auto r = c.query_with(
          "WITH j AS (SELECT id FROM jobs WHERE status = 'queued' ORDER BY id LIMIT 1 FOR UPDATE "
          "SKIP LOCKED) UPDATE jobs SET status = 'running', started_at = $1, progress = 0.05, "
          "lease_owner = $2, lease_expires_at = $3 FROM j WHERE jobs.id = j.id RETURNING "
          "jobs.kind, jobs.request, jobs.id",
          now_iso8601(), replica_id, lease_expires_at);
      if (r.rows() == 0) return std::nullopt;
      return ClaimedJob{r.text(0, 0), json::parse(r.text(0, 1)), r.int64(0, 2)};
    });
  }

  void set_progress(std::int64_t id, double progress) override {
    pool_.transaction([&](PgConnection& c) {
      c.query_with("UPDATE jobs SET progress = $1 WHERE id = $2 AND status = 'running'", progress,
                   id);
    });
  }

  Finish finish(std::int64_t id, const std::string& replica_id,
                const std::function<json()>& commit) override {
    return pool_.transaction([&](PgConnection& c) {
      // The row lock keeps a heartbeat of another replica from failing the job meanwhile.
      auto r = c.query_with(
          "SELECT cancel_requested, status, lease_owner FROM jobs WHERE id = $1 FOR UPDATE", id);
      if (r.rows() == 0 || r.text(0, 1) != "running" || r.optional_text(0, 2) != replica_id) {
        // The lease ran out and the job was failed meanwhile: what it computed is dropped.
        return Finish::lease_lost;
      }
      if (r.boolean(0, 0)) {
        c.query_with(
            "UPDATE jobs SET status = 'cancelled', finished_at = $1, error = 'cancelled on "
            "request' WHERE id = $2",
            now_iso8601(), id);
        return Finish::cancelled;
      }
      const json result = commit();  // its repository calls join this transaction
      c.query_with(
          "UPDATE jobs SET status = 'succeeded', progress = 1, result = $1, finished_at = $2 "
          "WHERE id = $3",
          result.dump(), now_iso8601(), id);
      return Finish::succeeded;
    });
  }

  void stopped(std::int64_t id, const std::string& status, const std::string& error) override {
    pool_.transaction([&](PgConnection& c) {
      c.query_with("UPDATE jobs SET status = $1, error = $2, finished_at = $3 WHERE id = $4",
                   status, error, now_iso8601(), id);
    });
  }

  void failed(std::int64_t id, const std::string& error, const std::string& code) override {
    pool_.transaction([&](PgConnection& c) {
      c.query_with(
          "UPDATE jobs SET status = CASE WHEN cancel_requested THEN 'cancelled' ELSE 'failed' "
          "END, error = $1, error_code = CASE WHEN cancel_requested THEN NULL ELSE $2::text END, "
          "finished_at = $3 WHERE id = $4",
          error, code, now_iso8601(), id);
    });
  }

 private:
  PgPool& pool_;
};

}  // namespace

std::unique_ptr<JobRepository> make_pg_job_repository(PgPool& pool) {
  return std::make_unique<PgJobRepository>(pool);
}

}  // namespace vvt::server::pg
