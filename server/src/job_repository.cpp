#include "job_repository.hpp"

#include "clock.hpp"
#include "database.hpp"

namespace vvt::server {

using nlohmann::json;

namespace {

constexpr const char* kJobColumns =
    "id, kind, status, progress, request, result, error, rerun_of, created_at, started_at, "
    "finished_at, cancel_requested, error_code";

JobRecord job_row(Statement& s) {
  JobRecord j;
  j.id = s.int64(0);
  j.kind = s.text(1);
  j.status = s.text(2);
  j.progress = s.real(3);
  j.request = json::parse(s.text(4));
  j.result = s.is_null(5) ? json(nullptr) : json::parse(s.text(5));
  j.error = s.optional_text(6);
  j.rerun_of = s.optional_int64(7);
  j.created_at = s.text(8);
  j.started_at = s.optional_text(9);
  j.finished_at = s.optional_text(10);
  j.cancel_requested = s.int64(11) != 0;
  j.error_code = s.optional_text(12);
  return j;
}

std::optional<JobRecord> select_job(Database& db, std::int64_t id) {
  auto s = db.prepare(sql_select(kJobColumns, " FROM jobs WHERE id = ?"));
  s->bind(1, id);
  if (!s->step()) return std::nullopt;
  return job_row(*s);
}

class SqliteJobRepository final : public JobRepository {
 public:
  explicit SqliteJobRepository(Store& store) : store_(store) {}

  JobRecord create(const json& request, std::optional<std::int64_t> rerun_of) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      db.prepare(
            "INSERT INTO jobs(kind, status, request, rerun_of, created_at) VALUES (?, 'queued', "
            "?, ?, ?)")
          ->bind(1, request.at("kind").get<std::string>())
          .bind(2, request.dump())
          .bind(3, rerun_of)
          .bind(4, now_iso8601())
          .run();
      JobRecord out = *select_job(db, db.last_insert_rowid());
      tx.commit();
      return out;
    });
  }

  std::optional<JobRecord> get(std::int64_t id) override {
    return store_.read([&](Database& db) { return select_job(db, id); });
  }

  Paged<JobRecord> list(const std::optional<std::string>& status,
                        const std::optional<std::string>& kind, std::int64_t limit,
                        std::int64_t offset) override {
    static constexpr const char* kWhere =
        " FROM jobs WHERE (?1 IS NULL OR status = ?1) AND (?2 IS NULL OR kind = ?2)";
    return store_.read([&](Database& db) {
      Paged<JobRecord> page;
      auto s = db.prepare(
          sql_select(kJobColumns, std::string(kWhere) + " ORDER BY id LIMIT ?3 OFFSET ?4"));
      s->bind(1, status).bind(2, kind).bind(3, limit).bind(4, offset);
      while (s->step()) page.items.push_back(job_row(*s));
      auto c = db.prepare(std::string("SELECT COUNT(*)") + kWhere);
      c->bind(1, status).bind(2, kind);
      c->step();
      page.total = c->int64(0);
      return page;
    });
  }

  Cancel cancel(std::int64_t id) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      auto job = select_job(db, id);
      if (!job) return Cancel{Cancel::not_found, std::nullopt};
      Cancel::Kind kind = Cancel::finished;
      if (job->status == "queued") {
        db.prepare(
              "UPDATE jobs SET status = 'cancelled', cancel_requested = 1, finished_at = ?, "
              "error = 'cancelled on request' WHERE id = ?")
            ->bind(1, now_iso8601())
            .bind(2, id)
            .run();
        kind = Cancel::cancelled;
      } else if (job->status == "running") {
        db.prepare("UPDATE jobs SET cancel_requested = 1 WHERE id = ?")->bind(1, id).run();
        kind = Cancel::requested;
      } else {
        return Cancel{Cancel::finished, std::move(job)};
      }
      Cancel out{kind, select_job(db, id)};
      tx.commit();
      return out;
    });
  }

  std::vector<std::int64_t> recover(const std::string& replica_id) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      // A job without a lease predates leases.
      db.prepare(
            "UPDATE jobs SET status = 'failed', finished_at = ?1, error = 'interrupted: the "
            "server stopped while the job was running; re-run it with POST "
            "/api/v1/jobs/{id}/rerun' WHERE status = 'running' AND (lease_owner IS NULL OR "
            "lease_owner = ?2)")
          ->bind(1, now_iso8601())
          .bind(2, replica_id)
          .run();
      std::vector<std::int64_t> queued;
      auto s = db.prepare("SELECT id FROM jobs WHERE status = 'queued' ORDER BY id");
      while (s->step()) queued.push_back(s->int64(0));
      tx.commit();
      return queued;
    });
  }

  int heartbeat(const std::string& replica_id, std::int64_t now_s, std::int64_t lease_s) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      db.prepare(
            "UPDATE jobs SET lease_expires_at = ?1 WHERE status = 'running' AND lease_owner = ?2")
          ->bind(1, now_s + lease_s)
          .bind(2, replica_id)
          .run();
      db.prepare(
            "UPDATE jobs SET status = 'failed', finished_at = ?1, error = 'interrupted: the "
            "server replica ' || lease_owner || ' running the job stopped renewing its lease; "
            "re-run it with POST /api/v1/jobs/{id}/rerun' WHERE status = 'running' AND "
            "lease_expires_at < ?2")
          ->bind(1, now_iso8601())
          .bind(2, now_s)
          .run();
      const int failed = db.changes();
      tx.commit();
      return failed;
    });
  }

  std::optional<ClaimedJob> claim(std::int64_t id, const std::string& replica_id,
                                  std::int64_t lease_expires_at) override {
    return store_.write([&](Database& db) -> std::optional<ClaimedJob> {
      Transaction tx(db);
      db.prepare(
            "UPDATE jobs SET status = 'running', started_at = ?1, progress = 0.05, lease_owner = "
            "?2, lease_expires_at = ?3 WHERE id = ?4 AND status = 'queued'")
          ->bind(1, now_iso8601())
          .bind(2, replica_id)
          .bind(3, lease_expires_at)
          .bind(4, id)
          .run();
      if (db.changes() == 0) return std::nullopt;  // cancelled while queued
      auto s = db.prepare("SELECT kind, request FROM jobs WHERE id = ?");
      s->bind(1, id);
      if (!s->step()) return std::nullopt;
      ClaimedJob out{s->text(0), json::parse(s->text(1)), id};
      tx.commit();
      return out;
    });
  }

  std::optional<ClaimedJob> claim_next(const std::string& replica_id,
                                       std::int64_t lease_expires_at) override {
    // Idle workers poll: a read first keeps them off the single write lock while nothing is
    // queued (most of the time).
    const bool any = store_.read([](Database& db) {
      auto s = db.prepare("SELECT EXISTS(SELECT 1 FROM jobs WHERE status = 'queued')");
      s->step();
      return s->int64(0) != 0;
    });
    if (!any) return std::nullopt;
    // The writer is serialised: the select and the update are one claim.
    return store_.write([&](Database& db) -> std::optional<ClaimedJob> {
      Transaction tx(db);
      std::int64_t id = 0;
      {
        auto s = db.prepare("SELECT id FROM jobs WHERE status = 'queued' ORDER BY id LIMIT 1");
        if (!s->step()) return std::nullopt;
        id = s->int64(0);
      }
      auto out = claim(id, replica_id, lease_expires_at);  // nests as a savepoint
      tx.commit();
      return out;
    });
  }

  void set_progress(std::int64_t id, double progress) override {
    store_.write([&](Database& db) {
      db.prepare("UPDATE jobs SET progress = ? WHERE id = ? AND status = 'running'")
          ->bind(1, progress)
          .bind(2, id)
          .run();
    });
  }

  Finish finish(std::int64_t id, const std::string& replica_id,
                const std::function<json()>& commit) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      auto c = db.prepare("SELECT cancel_requested, status, lease_owner FROM jobs WHERE id = ?");
      c->bind(1, id);
      if (!c->step() || c->text(1) != "running" || c->optional_text(2) != replica_id) {
        // The lease ran out (a stalled heartbeat) and the job was failed meanwhile: what it
        // computed is dropped rather than written over that record.
        return Finish::lease_lost;
      }
      if (c->int64(0) != 0) {
        db.prepare(
              "UPDATE jobs SET status = 'cancelled', finished_at = ?, error = 'cancelled on "
              "request' WHERE id = ?")
            ->bind(1, now_iso8601())
            .bind(2, id)
            .run();
        tx.commit();
        return Finish::cancelled;
      }
      const json result = commit();
      db.prepare(
            "UPDATE jobs SET status = 'succeeded', progress = 1, result = ?, finished_at = ? "
            "WHERE id = ?")
          ->bind(1, result.dump())
          .bind(2, now_iso8601())
          .bind(3, id)
          .run();
      tx.commit();
      return Finish::succeeded;
    });
  }

  void stopped(std::int64_t id, const std::string& status, const std::string& error) override {
    store_.write([&](Database& db) {
      db.prepare("UPDATE jobs SET status = ?, error = ?, finished_at = ? WHERE id = ?")
          ->bind(1, status)
          .bind(2, error)
          .bind(3, now_iso8601())
          .bind(4, id)
          .run();
    });
  }

  void failed(std::int64_t id, const std::string& error, const std::string& code) override {
    store_.write([&](Database& db) {
      db.prepare(
            "UPDATE jobs SET status = CASE cancel_requested WHEN 0 THEN 'failed' ELSE "
            "'cancelled' END, error = ?, error_code = CASE cancel_requested WHEN 0 THEN ? ELSE "
            "NULL END, finished_at = ? WHERE id = ?")
          ->bind(1, error)
          .bind(2, code)
          .bind(3, now_iso8601())
          .bind(4, id)
          .run();
    });
  }

 private:
  Store& store_;
};

}  // namespace

std::unique_ptr<JobRepository> make_sqlite_job_repository(Store& store) {
  return std::make_unique<SqliteJobRepository>(store);
}

}  // namespace vvt::server
