#include "pg/pg_agent_repository.hpp"

#include <string>
#include <utility>

#include "clock.hpp"
#include "pg/pg_sample_chunks.hpp"
#include "routes_common.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/multirate_record.hpp"

namespace vvt::server::pg {

namespace {

namespace pa = api::agent;

std::int64_t pg_message_seq(const pa::AgentMessage& m) {
  if (const auto seq = pa::sequence_number(m)) return *seq;
  throw InvalidArgument("only samples, fault and experiment_done carry a sequence number");
}

constexpr const char* kPgDeploymentColumns =
    "id, controller_id, bench_id, status, validation, created_at, updated_at";

nlohmann::json pg_deployment_json(const PgResult& r, int i) {
  return {{"id", r.int64(i, 0)},
          {"controller_id", r.int64(i, 1)},
          {"bench_id", r.int64(i, 2)},
          {"status", r.text(i, 3)},
          {"version", r.int64(i, 0)},
          {"validation", stored_json(r.text(i, 4))},
          {"created_at", r.text(i, 5)},
          {"updated_at", r.is_null(i, 6) ? nlohmann::json(nullptr) : nlohmann::json(r.text(i, 6))}};
}

void pg_set_deployment_status(PgConnection& c, std::int64_t id, const std::string& status,
                              const std::string& now) {
  c.query_with("UPDATE deployments SET status = $1, updated_at = $2 WHERE id = $3", status, now,
               id);
}

void pg_add_deployment_event(PgConnection& c, std::int64_t id, const std::string& status,
                             const std::string& detail, const std::string& now) {
  c.query_with(
      "INSERT INTO deployment_events(deployment_id, status, detail, created_at) VALUES ($1, $2, "
      "$3, $4)",
      id, status, detail, now);
}

struct PgRunningExperiment {
  std::int64_t ticks = 0;
  std::int64_t measurements = 0;
  double input_period_s = 0.0;
};

std::optional<PgRunningExperiment> pg_running(PgConnection& c, std::int64_t bench_id,
                                              std::int64_t experiment_id) {
  auto r = c.query_with(
      "SELECT tick_count, measurement_count, input_period_s FROM experiments WHERE id = $1 AND "
      "bench_id = $2 AND status = 'running'",
      experiment_id, bench_id);
  if (r.rows() == 0) return std::nullopt;
  return PgRunningExperiment{r.int64(0, 0), r.int64(0, 1), r.real(0, 2)};
}

void pg_reject(ApplyOutcome& out, std::string code, std::string reason) {
  out.kind = ApplyOutcome::Kind::rejected;
  out.code = std::move(code);
  out.reason = std::move(reason);
}

std::string pg_not_running(std::int64_t experiment_id) {
  return "experiment_id: experiment " + std::to_string(experiment_id) +
         " is not running on this bench";
}

void pg_append_samples(PgConnection& c, std::int64_t bench_id, const pa::Samples& s,
                       ApplyOutcome& out) {
  const auto exp = pg_running(c, bench_id, s.experiment_id);
  if (!exp) return pg_reject(out, "not_running", pg_not_running(s.experiment_id));
  if (s.first_tick != exp->ticks) {
    return pg_reject(out, "invalid_field",
                     "first_tick: expected " + std::to_string(exp->ticks) + ", got " +
                         std::to_string(s.first_tick));
  }
  pg_append_chunk(c, s.experiment_id, "ticks", exp->ticks, s.r, s.u);
  if (!s.y.empty()) {
    pg_append_chunk(c, s.experiment_id, "measurements", exp->measurements, s.y_time, s.y);
  }
  c.query_with(
      "UPDATE experiments SET tick_count = tick_count + $1, measurement_count = measurement_count "
      "+ $2 WHERE id = $3",
      static_cast<std::int64_t>(s.r.size()), static_cast<std::int64_t>(s.y.size()),
      s.experiment_id);
}

void pg_insert_fault(PgConnection& c, std::int64_t bench_id, const pa::Fault& f) {
  std::optional<std::int64_t> experiment;
  if (f.experiment_id && c.query_with("SELECT 1 FROM experiments WHERE id = $1 AND bench_id = $2",
                                      *f.experiment_id, bench_id)
                                 .rows() > 0) {
    experiment = f.experiment_id;
  }
  const std::string now = now_iso8601();
  c.query_with(
      "INSERT INTO faults(bench_id, experiment_id, reason, tick, controller_version, created_at) "
      "VALUES ($1, $2, $3, $4, $5, $6)",
      bench_id, experiment, f.reason, f.tick, f.controller_version, now);
  // The deployment running at the fault is now in fallback.
  if (f.controller_version > 0) {
    const auto changed = c.query_with(
                              "UPDATE deployments SET status = 'fallback', updated_at = $1 WHERE "
                              "id = $2 AND status = 'active'",
                              now, f.controller_version)
                             .affected();
    if (changed > 0) pg_add_deployment_event(c, f.controller_version, "fallback", f.reason, now);
  }
}

void pg_finish_experiment(PgConnection& c, std::int64_t bench_id, const pa::ExperimentDone& d,
                          ApplyOutcome& out) {
  const auto exp = pg_running(c, bench_id, d.experiment_id);
  if (!exp) return pg_reject(out, "not_running", pg_not_running(d.experiment_id));
  ident::MultirateRecord record;
  pg_load_samples(c, d.experiment_id, record);
  const ExperimentEnd end =
      experiment_end(d, std::move(record), exp->ticks, exp->measurements, exp->input_period_s);
  const std::string& status = end.status;
  const std::string& error = end.error;
  c.query_with(
      "UPDATE experiments SET status = $1, error = $2, agent_checksum = $3, finished_at = $4 "
      "WHERE id = $5",
      status, error.empty() ? std::optional<std::string>() : std::optional<std::string>(error),
      d.checksum, now_iso8601(), d.experiment_id);
  out.experiment_status = status;
}

class PgAgentRepository final : public AgentRepository {
 public:
  explicit PgAgentRepository(PgPool& pool) : pool_(pool) {}

  std::optional<BenchIdentity> bench_by_token_hash(const std::string& hash) override {
    return bench_where("agent_token_hash = $1", hash);
  }

  std::optional<BenchIdentity> bench(std::int64_t id) override {
    return bench_where("id = $1", id);
  }

  std::int64_t last_seq(std::int64_t bench_id) override {
    return pool_.transaction([&](PgConnection& c) -> std::int64_t {
      auto r = c.query_with("SELECT last_seq FROM benches WHERE id = $1", bench_id);
      return r.rows() > 0 ? r.int64(0, 0) : 0;
    });
  }

  void touch(std::int64_t bench_id, const std::string& status) override {
    pool_.transaction([&](PgConnection& c) {
      c.query_with("UPDATE benches SET status = $1, last_seen_at = $2 WHERE id = $3", status,
                   now_iso8601(), bench_id);
    });
  }

  ApplyOutcome apply(std::int64_t bench_id, const pa::AgentMessage& message) override {
    const std::int64_t seq = pg_message_seq(message);
    return pool_.transaction([&](PgConnection& c) {
      ApplyOutcome out;
      // The bench row lock orders the messages of one bench across connections and replicas:
      // a resent message waits for the first to commit, then finds it applied (duplicate).
      auto last = c.query_with("SELECT last_seq FROM benches WHERE id = $1 FOR UPDATE", bench_id);
      if (last.rows() == 0) throw InvalidArgument("bench " + std::to_string(bench_id) + " is gone");
      if (auto refused = out_of_sequence(seq, last.int64(0, 0))) return *refused;
      if (const auto* s = std::get_if<pa::Samples>(&message)) {
        pg_append_samples(c, bench_id, *s, out);
      } else if (const auto* f = std::get_if<pa::Fault>(&message)) {
        pg_insert_fault(c, bench_id, *f);
      } else {
        pg_finish_experiment(c, bench_id, std::get<pa::ExperimentDone>(message), out);
      }
      // A rejected message is consumed too: the agent must not resend it forever.
      c.query_with("UPDATE benches SET last_seq = $1, last_seen_at = $2 WHERE id = $3", seq,
                   now_iso8601(), bench_id);
      return out;
    });
  }

  std::optional<std::int64_t> create_bench_experiment(const NewBenchExperiment& e) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<std::int64_t> {
      // The bench row lock makes the check and the insert one step against another replica
      // starting an experiment on the same bench.
      if (c.query_with("SELECT 1 FROM benches WHERE id = $1 FOR UPDATE", e.bench_id).rows() > 0 &&
          c.query_with("SELECT 1 FROM experiments WHERE bench_id = $1 AND status = 'running'",
                       e.bench_id)
                  .rows() > 0) {
        return std::nullopt;
      }
      const std::string now = now_iso8601();
      const PgParam params[] = {e.bench_id,
                                e.kind,
                                e.name,
                                e.input_period_s,
                                e.kp,
                                e.operating_point.rpm,
                                e.operating_point.oil_psi,
                                e.operating_point.oil_temp_c,
                                e.metadata.dump(),
                                e.config.dump(),
                                now,
                                now};
      return c
          .query(
              "INSERT INTO experiments(bench_id, kind, name, status, input_period_s, kp, rpm, "
              "oil_psi, oil_temp_c, metadata, config, created_at, started_at) VALUES ($1, $2, "
              "$3, 'running', $4, $5, $6, $7, $8, $9, $10, $11, $12) RETURNING id",
              params)
          .int64(0, 0);
    });
  }

  void fail_experiment(std::int64_t experiment_id, const std::string& reason) override {
    pool_.transaction([&](PgConnection& c) {
      c.query_with(
          "UPDATE experiments SET status = 'failed', error = $1, finished_at = $2 WHERE id = $3 "
          "AND status = 'running'",
          reason, now_iso8601(), experiment_id);
    });
  }

  std::optional<std::int64_t> running_experiment(std::int64_t bench_id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<std::int64_t> {
      auto r = c.query_with(
          "SELECT id FROM experiments WHERE bench_id = $1 AND status = 'running' ORDER BY id LIMIT "
          "1",
          bench_id);
      if (r.rows() == 0) return std::nullopt;
      return r.int64(0, 0);
    });
  }

  nlohmann::json faults(std::int64_t bench_id, std::int64_t limit, std::int64_t offset) override {
    return pool_.transaction([&](PgConnection& c) {
      nlohmann::json items = nlohmann::json::array();
      auto r = c.query_with(
          "SELECT id, experiment_id, reason, tick, controller_version, created_at FROM faults "
          "WHERE bench_id = $1 ORDER BY id DESC LIMIT $2 OFFSET $3",
          bench_id, limit, offset);
      for (int i = 0; i < r.rows(); ++i) {
        items.push_back({{"id", r.int64(i, 0)},
                         {"bench_id", bench_id},
                         {"experiment_id", r.is_null(i, 1) ? nlohmann::json(nullptr)
                                                           : nlohmann::json(r.int64(i, 1))},
                         {"reason", r.text(i, 2)},
                         {"tick", r.int64(i, 3)},
                         {"controller_version", r.int64(i, 4)},
                         {"created_at", r.text(i, 5)}});
      }
      const auto total =
          c.query_with("SELECT count(*) FROM faults WHERE bench_id = $1", bench_id).int64(0, 0);
      return nlohmann::json{{"items", std::move(items)}, {"total", total}};
    });
  }

  std::int64_t create_deployment(std::int64_t controller_id, std::int64_t bench_id,
                                 const nlohmann::json& validation) override {
    return pool_.transaction([&](PgConnection& c) {
      const std::string now = now_iso8601();
      const auto id = c.query_with(
                           "INSERT INTO deployments(controller_id, bench_id, status, validation, "
                           "created_at, updated_at) VALUES ($1, $2, 'pending', $3, $4, $5) "
                           "RETURNING id",
                           controller_id, bench_id, validation.dump(), now, now)
                          .int64(0, 0);
      pg_add_deployment_event(c, id, "pending", "validated; sent to the agent", now);
      return id;
    });
  }

  void deployment_status(std::int64_t deployment_id, const std::string& status,
                         const std::string& detail) override {
    pool_.transaction([&](PgConnection& c) {
      const std::string now = now_iso8601();
      auto bench = c.query_with("SELECT bench_id FROM deployments WHERE id = $1", deployment_id);
      if (bench.rows() == 0) return;
      const auto bench_id = bench.int64(0, 0);
      if (status == "active") {
        // The deployment it replaces; the bench row lock orders two activations on one bench.
        c.query_with("SELECT 1 FROM benches WHERE id = $1 FOR UPDATE", bench_id);
        auto old = c.query_with(
            "SELECT id FROM deployments WHERE bench_id = $1 AND status IN ('active', 'fallback') "
            "AND id <> $2 ORDER BY id",
            bench_id, deployment_id);
        for (int i = 0; i < old.rows(); ++i) {
          const auto id = old.int64(i, 0);
          pg_set_deployment_status(c, id, "replaced", now);
          pg_add_deployment_event(c, id, "replaced", "deployment " + std::to_string(deployment_id),
                                  now);
        }
      }
      pg_set_deployment_status(c, deployment_id, status, now);
      pg_add_deployment_event(c, deployment_id, status, detail, now);
    });
  }

  std::optional<nlohmann::json> deployment(std::int64_t deployment_id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<nlohmann::json> {
      auto r = c.query_with(
          std::string("SELECT ") + kPgDeploymentColumns + " FROM deployments WHERE id = $1",
          deployment_id);
      if (r.rows() == 0) return std::nullopt;
      nlohmann::json out = pg_deployment_json(r, 0);
      nlohmann::json history = nlohmann::json::array();
      auto h = c.query_with(
          "SELECT status, detail, created_at FROM deployment_events WHERE deployment_id = $1 "
          "ORDER BY id",
          deployment_id);
      for (int i = 0; i < h.rows(); ++i) {
        history.push_back(
            {{"status", h.text(i, 0)}, {"detail", h.text(i, 1)}, {"at", h.text(i, 2)}});
      }
      out["history"] = std::move(history);
      return out;
    });
  }

  nlohmann::json deployments(std::optional<std::int64_t> bench_id, std::int64_t limit,
                             std::int64_t offset) override {
    static constexpr const char* kWhere =
        " FROM deployments WHERE ($1::bigint IS NULL OR bench_id = $1)";
    return pool_.transaction([&](PgConnection& c) {
      nlohmann::json items = nlohmann::json::array();
      auto r = c.query_with(std::string("SELECT ") + kPgDeploymentColumns + kWhere +
                                " ORDER BY id DESC LIMIT $2 OFFSET $3",
                            bench_id, limit, offset);
      for (int i = 0; i < r.rows(); ++i) items.push_back(pg_deployment_json(r, i));
      const auto total =
          c.query_with(std::string("SELECT count(*)") + kWhere, bench_id).int64(0, 0);
      return nlohmann::json{{"items", std::move(items)}, {"total", total}};
    });
  }

  std::optional<std::int64_t> active_deployment(std::int64_t bench_id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<std::int64_t> {
      auto r = c.query_with(
          "SELECT id FROM deployments WHERE bench_id = $1 AND status IN ('active', 'fallback') "
          "ORDER BY id DESC LIMIT 1",
          bench_id);
      if (r.rows() == 0) return std::nullopt;
      return r.int64(0, 0);
    });
  }

 private:
  template <class Key>
  std::optional<BenchIdentity> bench_where(const char* condition, const Key& key) {
    return pool_.transaction([&](PgConnection& c) -> std::optional<BenchIdentity> {
      auto r = c.query_with(
          std::string("SELECT id, name, driver, last_seq FROM benches WHERE ") + condition, key);
      if (r.rows() == 0) return std::nullopt;
      return BenchIdentity{r.int64(0, 0), r.text(0, 1), r.text(0, 2), r.int64(0, 3)};
    });
  }

  PgPool& pool_;
};

}  // namespace

std::unique_ptr<AgentRepository> make_pg_agent_repository(PgPool& pool) {
  return std::make_unique<PgAgentRepository>(pool);
}

}  // namespace vvt::server::pg
