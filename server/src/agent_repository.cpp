#include "agent_repository.hpp"

#include <string>
#include <utility>

#include "clock.hpp"
#include "experiment_repository.hpp"
#include "routes_common.hpp"
#include "sample_chunks.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/multirate_record.hpp"

namespace vvt::server {

using nlohmann::json;
namespace aa = api::agent;

namespace {

std::int64_t message_seq(const aa::AgentMessage& m) {
  if (const auto seq = aa::sequence_number(m)) return *seq;
  throw InvalidArgument("only samples, fault and experiment_done carry a sequence number");
}

class SqliteAgentRepository final : public AgentRepository {
 public:
  explicit SqliteAgentRepository(Store& store) : store_(store) {}

  std::optional<BenchIdentity> bench_by_token_hash(const std::string& hash) override {
    return bench_where("agent_token_hash = ?", hash);
  }

  std::optional<BenchIdentity> bench(std::int64_t id) override { return bench_where("id = ?", id); }

  std::int64_t last_seq(std::int64_t bench_id) override {
    return store_.write([&](Database& db) {
      auto s = db.prepare("SELECT last_seq FROM benches WHERE id = ?");
      s->bind(1, bench_id);
      return s->step() ? s->int64(0) : 0;
    });
  }

  void touch(std::int64_t bench_id, const std::string& status) override {
    store_.write([&](Database& db) {
      db.prepare("UPDATE benches SET status = ?, last_seen_at = ? WHERE id = ?")
          ->bind(1, status)
          .bind(2, now_iso8601())
          .bind(3, bench_id)
          .run();
    });
  }

  ApplyOutcome apply(std::int64_t bench_id, const aa::AgentMessage& message) override {
    const std::int64_t seq = message_seq(message);
    return store_.write([&](Database& db) {
      Transaction tx(db);
      ApplyOutcome out;
      auto last = db.prepare("SELECT last_seq FROM benches WHERE id = ?");
      last->bind(1, bench_id);
      if (!last->step()) throw InvalidArgument("bench " + std::to_string(bench_id) + " is gone");
      if (auto refused = out_of_sequence(seq, last->int64(0))) return *refused;
      if (const auto* s = std::get_if<aa::Samples>(&message)) {
        append_samples(db, bench_id, *s, out);
      } else if (const auto* f = std::get_if<aa::Fault>(&message)) {
        insert_fault(db, bench_id, *f);
      } else {
        finish_experiment(db, bench_id, std::get<aa::ExperimentDone>(message), out);
      }
      // A rejected message is consumed too: the agent must not resend it forever.
      db.prepare("UPDATE benches SET last_seq = ?, last_seen_at = ? WHERE id = ?")
          ->bind(1, seq)
          .bind(2, now_iso8601())
          .bind(3, bench_id)
          .run();
      tx.commit();
      return out;
    });
  }

  std::optional<std::int64_t> create_bench_experiment(const NewBenchExperiment& e) override {
    return store_.write([&](Database& db) -> std::optional<std::int64_t> {
      Transaction tx(db);
      auto busy = db.prepare("SELECT 1 FROM experiments WHERE bench_id = ? AND status = 'running'");
      busy->bind(1, e.bench_id);
      if (busy->step()) return std::nullopt;
      const std::string now = now_iso8601();
      db.prepare(
            "INSERT INTO experiments(bench_id, kind, name, status, input_period_s, kp, rpm, "
            "oil_psi, oil_temp_c, metadata, config, created_at, started_at) VALUES (?, ?, ?, "
            "'running', ?, ?, ?, ?, ?, ?, ?, ?, ?)")
          ->bind(1, e.bench_id)
          .bind(2, e.kind)
          .bind(3, e.name)
          .bind(4, e.input_period_s)
          .bind(5, e.kp)
          .bind(6, e.operating_point.rpm)
          .bind(7, e.operating_point.oil_psi)
          .bind(8, e.operating_point.oil_temp_c)
          .bind(9, e.metadata.dump())
          .bind(10, e.config.dump())
          .bind(11, now)
          .bind(12, now)
          .run();
      const auto id = db.last_insert_rowid();
      tx.commit();
      return id;
    });
  }

  void fail_experiment(std::int64_t experiment_id, const std::string& reason) override {
    store_.write([&](Database& db) {
      db.prepare(
            "UPDATE experiments SET status = 'failed', error = ?, finished_at = ? WHERE id = ? "
            "AND status = 'running'")
          ->bind(1, reason)
          .bind(2, now_iso8601())
          .bind(3, experiment_id)
          .run();
    });
  }

  std::optional<std::int64_t> running_experiment(std::int64_t bench_id) override {
    return store_.write([&](Database& db) -> std::optional<std::int64_t> {
      auto s = db.prepare("SELECT id FROM experiments WHERE bench_id = ? AND status = 'running'");
      s->bind(1, bench_id);
      if (!s->step()) return std::nullopt;
      return s->int64(0);
    });
  }

  json faults(std::int64_t bench_id, std::int64_t limit, std::int64_t offset) override {
    return store_.read([&](Database& db) {
      json items = json::array();
      auto s = db.prepare(
          "SELECT id, experiment_id, reason, tick, controller_version, created_at FROM faults "
          "WHERE bench_id = ? ORDER BY id DESC LIMIT ? OFFSET ?");
      s->bind(1, bench_id).bind(2, limit).bind(3, offset);
      while (s->step()) {
        items.push_back({{"id", s->int64(0)},
                         {"bench_id", bench_id},
                         {"experiment_id", s->is_null(1) ? json(nullptr) : json(s->int64(1))},
                         {"reason", s->text(2)},
                         {"tick", s->int64(3)},
                         {"controller_version", s->int64(4)},
                         {"created_at", s->text(5)}});
      }
      auto c = db.prepare("SELECT COUNT(*) FROM faults WHERE bench_id = ?");
      c->bind(1, bench_id);
      c->step();
      return json{{"items", std::move(items)}, {"total", c->int64(0)}};
    });
  }

  std::int64_t create_deployment(std::int64_t controller_id, std::int64_t bench_id,
                                 const json& validation) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      const std::string now = now_iso8601();
      db.prepare(
            "INSERT INTO deployments(controller_id, bench_id, status, validation, created_at, "
            "updated_at) VALUES (?, ?, 'pending', ?, ?, ?)")
          ->bind(1, controller_id)
          .bind(2, bench_id)
          .bind(3, validation.dump())
          .bind(4, now)
          .bind(5, now)
          .run();
      const auto id = db.last_insert_rowid();
      add_event(db, id, "pending", "validated; sent to the agent", now);
      tx.commit();
      return id;
    });
  }

  void deployment_status(std::int64_t deployment_id, const std::string& status,
                         const std::string& detail) override {
    store_.write([&](Database& db) {
      Transaction tx(db);
      const std::string now = now_iso8601();
      auto bench = db.prepare("SELECT bench_id FROM deployments WHERE id = ?");
      bench->bind(1, deployment_id);
      if (!bench->step()) return;
      const auto bench_id = bench->int64(0);
      if (status == "active") {
        // The deployment it replaces.
        auto old = db.prepare(
            "SELECT id FROM deployments WHERE bench_id = ? AND status IN ('active', 'fallback') "
            "AND id <> ?");
        old->bind(1, bench_id).bind(2, deployment_id);
        std::vector<std::int64_t> replaced;
        while (old->step()) replaced.push_back(old->int64(0));
        for (auto id : replaced) {
          set_status(db, id, "replaced", now);
          add_event(db, id, "replaced", "deployment " + std::to_string(deployment_id), now);
        }
      }
      set_status(db, deployment_id, status, now);
      add_event(db, deployment_id, status, detail, now);
      tx.commit();
    });
  }

  std::optional<json> deployment(std::int64_t deployment_id) override {
    return store_.read([&](Database& db) -> std::optional<json> {
      auto s = db.prepare(sql_select(kDeploymentColumns, " FROM deployments WHERE id = ?"));
      s->bind(1, deployment_id);
      if (!s->step()) return std::nullopt;
      json out = deployment_json(*s);
      json history = json::array();
      auto h = db.prepare(
          "SELECT status, detail, created_at FROM deployment_events WHERE deployment_id = ? ORDER "
          "BY id");
      h->bind(1, deployment_id);
      while (h->step()) {
        history.push_back({{"status", h->text(0)}, {"detail", h->text(1)}, {"at", h->text(2)}});
      }
      out["history"] = std::move(history);
      return out;
    });
  }

  json deployments(std::optional<std::int64_t> bench_id, std::int64_t limit,
                   std::int64_t offset) override {
    return store_.read([&](Database& db) {
      json items = json::array();
      auto s = db.prepare(sql_select(
          kDeploymentColumns,
          " FROM deployments WHERE (?1 IS NULL OR bench_id = ?1) ORDER BY id DESC LIMIT ?2 "
          "OFFSET ?3"));
      s->bind(1, bench_id).bind(2, limit).bind(3, offset);
      while (s->step()) items.push_back(deployment_json(*s));
      auto c = db.prepare("SELECT COUNT(*) FROM deployments WHERE (?1 IS NULL OR bench_id = ?1)");
      c->bind(1, bench_id);
      c->step();
      return json{{"items", std::move(items)}, {"total", c->int64(0)}};
    });
  }

  std::optional<std::int64_t> active_deployment(std::int64_t bench_id) override {
    return store_.read([&](Database& db) -> std::optional<std::int64_t> {
      auto s = db.prepare(
          "SELECT id FROM deployments WHERE bench_id = ? AND status IN ('active', 'fallback') "
          "ORDER BY id DESC LIMIT 1");
      s->bind(1, bench_id);
      if (!s->step()) return std::nullopt;
      return s->int64(0);
    });
  }

 private:
  template <class Key>
  std::optional<BenchIdentity> bench_where(const char* condition, const Key& key) {
    return store_.read([&](Database& db) -> std::optional<BenchIdentity> {
      auto s = db.prepare(sql_select("id, name, driver, last_seq",
                                     std::string(" FROM benches WHERE ") + condition));
      s->bind(1, key);
      if (!s->step()) return std::nullopt;
      return BenchIdentity{s->int64(0), s->text(1), s->text(2), s->int64(3)};
    });
  }

  static constexpr const char* kDeploymentColumns =
      "id, controller_id, bench_id, status, validation, created_at, updated_at";

  static json deployment_json(Statement& s) {
    return {
        {"id", s.int64(0)},        {"controller_id", s.int64(1)},
        {"bench_id", s.int64(2)},  {"status", s.text(3)},
        {"version", s.int64(0)},   {"validation", stored_json(s.text(4))},
        {"created_at", s.text(5)}, {"updated_at", s.is_null(6) ? json(nullptr) : json(s.text(6))}};
  }

  static void set_status(Database& db, std::int64_t id, const std::string& status,
                         const std::string& now) {
    db.prepare("UPDATE deployments SET status = ?, updated_at = ? WHERE id = ?")
        ->bind(1, status)
        .bind(2, now)
        .bind(3, id)
        .run();
  }

  static void add_event(Database& db, std::int64_t id, const std::string& status,
                        const std::string& detail, const std::string& now) {
    db.prepare(
          "INSERT INTO deployment_events(deployment_id, status, detail, created_at) VALUES (?, ?, "
          "?, ?)")
        ->bind(1, id)
        .bind(2, status)
        .bind(3, detail)
        .bind(4, now)
        .run();
  }

  struct RunningExperiment {
    std::int64_t ticks = 0;
    std::int64_t measurements = 0;
    double input_period_s = 0.0;
  };

  static std::optional<RunningExperiment> running(Database& db, std::int64_t bench_id,
                                                  std::int64_t experiment_id) {
    auto s = db.prepare(
        "SELECT tick_count, measurement_count, input_period_s FROM experiments WHERE id = ? AND "
        "bench_id = ? AND status = 'running'");
    s->bind(1, experiment_id).bind(2, bench_id);
    if (!s->step()) return std::nullopt;
    return RunningExperiment{s->int64(0), s->int64(1), s->real(2)};
  }

  static void reject(ApplyOutcome& out, std::string code, std::string reason) {
    out.kind = ApplyOutcome::Kind::rejected;
    out.code = std::move(code);
    out.reason = std::move(reason);
  }

  static void append_chunk(Database& db, std::int64_t experiment_id, const char* stream,
                           std::int64_t first, const std::vector<double>& a,
                           const std::vector<double>& b) {
    const auto n = static_cast<Eigen::Index>(a.size());
    const Eigen::VectorXd ca = Eigen::Map<const Eigen::VectorXd>(a.data(), n);
    const Eigen::VectorXd cb = Eigen::Map<const Eigen::VectorXd>(b.data(), n);
    const Eigen::VectorXd* columns[] = {&ca, &cb};
    const auto bytes = encode_columns(columns, 0, n);
    auto next = db.prepare(
        "SELECT COALESCE(MAX(chunk_index) + 1, 0) FROM sample_chunks WHERE experiment_id = ? AND "
        "stream = ?");
    next->bind(1, experiment_id).bind(2, stream);
    next->step();
    const auto chunk = next->int64(0);
    db.prepare(
          "INSERT INTO sample_chunks(experiment_id, stream, chunk_index, first_sample, "
          "sample_count, data) VALUES (?, ?, ?, ?, ?, ?)")
        ->bind(1, experiment_id)
        .bind(2, stream)
        .bind(3, chunk)
        .bind(4, first)
        .bind(5, static_cast<std::int64_t>(n))
        .bind_blob(6, bytes)
        .run();
  }

  static void append_samples(Database& db, std::int64_t bench_id, const aa::Samples& s,
                             ApplyOutcome& out) {
    const auto exp = running(db, bench_id, s.experiment_id);
    if (!exp) {
      return reject(out, "not_running",
                    "experiment_id: experiment " + std::to_string(s.experiment_id) +
                        " is not running on this bench");
    }
    if (s.first_tick != exp->ticks) {
      return reject(out, "invalid_field",
                    "first_tick: expected " + std::to_string(exp->ticks) + ", got " +
                        std::to_string(s.first_tick));
    }
    append_chunk(db, s.experiment_id, "ticks", exp->ticks, s.r, s.u);
    if (!s.y.empty()) {
      append_chunk(db, s.experiment_id, "measurements", exp->measurements, s.y_time, s.y);
    }
    db.prepare(
          "UPDATE experiments SET tick_count = tick_count + ?, measurement_count = "
          "measurement_count + ? WHERE id = ?")
        ->bind(1, static_cast<std::int64_t>(s.r.size()))
        .bind(2, static_cast<std::int64_t>(s.y.size()))
        .bind(3, s.experiment_id)
        .run();
  }

  static void insert_fault(Database& db, std::int64_t bench_id, const aa::Fault& f) {
    std::optional<std::int64_t> experiment;
    if (f.experiment_id) {
      auto s = db.prepare("SELECT 1 FROM experiments WHERE id = ? AND bench_id = ?");
      s->bind(1, *f.experiment_id).bind(2, bench_id);
      if (s->step()) experiment = f.experiment_id;
    }
    db.prepare(
          "INSERT INTO faults(bench_id, experiment_id, reason, tick, controller_version, "
          "created_at) VALUES (?, ?, ?, ?, ?, ?)")
        ->bind(1, bench_id)
        .bind(2, experiment)
        .bind(3, f.reason)
        .bind(4, f.tick)
        .bind(5, f.controller_version)
        .bind(6, now_iso8601())
        .run();
    // The deployment running at the fault is now in fallback.
    if (f.controller_version > 0) {
      db.prepare(
            "UPDATE deployments SET status = 'fallback', updated_at = ? WHERE id = ? AND status = "
            "'active'")
          ->bind(1, now_iso8601())
          .bind(2, f.controller_version)
          .run();
      if (db.changes() > 0) {
        add_event(db, f.controller_version, "fallback", f.reason, now_iso8601());
      }
    }
  }

  static void finish_experiment(Database& db, std::int64_t bench_id, const aa::ExperimentDone& d,
                                ApplyOutcome& out) {
    const auto exp = running(db, bench_id, d.experiment_id);
    if (!exp) {
      return reject(out, "not_running",
                    "experiment_id: experiment " + std::to_string(d.experiment_id) +
                        " is not running on this bench");
    }
    ident::MultirateRecord record;
    load_samples(db, d.experiment_id, record);
    const ExperimentEnd end =
        experiment_end(d, std::move(record), exp->ticks, exp->measurements, exp->input_period_s);
    const std::string& status = end.status;
    const std::string& error = end.error;
    db.prepare(
          "UPDATE experiments SET status = ?, error = ?, agent_checksum = ?, finished_at = ? "
          "WHERE id = ?")
        ->bind(1, status)
        .bind(2, error.empty() ? std::optional<std::string>() : std::optional<std::string>(error))
        .bind(3, d.checksum)
        .bind(4, now_iso8601())
        .bind(5, d.experiment_id)
        .run();
    out.experiment_status = status;
  }

  Store& store_;
};

}  // namespace

std::optional<ApplyOutcome> out_of_sequence(std::int64_t seq, std::int64_t applied) {
  ApplyOutcome out;
  if (seq <= applied) {
    out.kind = ApplyOutcome::Kind::duplicate;
  } else if (seq != applied + 1) {
    out.kind = ApplyOutcome::Kind::gap;
    out.expected_seq = applied + 1;
  } else {
    return std::nullopt;
  }
  return out;
}

ExperimentEnd experiment_end(const aa::ExperimentDone& d, ident::MultirateRecord record,
                             std::int64_t stored_ticks, std::int64_t stored_measurements,
                             double input_period_s) {
  ExperimentEnd end{d.status, d.reason};
  // What was stored must be what the agent recorded, sample for sample.
  aa::SampleChecksum checksum;
  for (Eigen::Index k = 0; k < record.r.size(); ++k) checksum.add_tick(record.r(k), record.u(k));
  for (Eigen::Index k = 0; k < record.y.size(); ++k) {
    checksum.add_measurement(record.y_time(k), record.y(k));
  }
  if (stored_ticks != d.tick_count || stored_measurements != d.measurement_count ||
      checksum.hex() != d.checksum) {
    end.status = "failed";
    end.error = "stored samples differ from the agent's: " + std::to_string(stored_ticks) +
                " ticks, " + std::to_string(stored_measurements) + " measurements, checksum " +
                checksum.hex() + " stored; " + std::to_string(d.tick_count) + ", " +
                std::to_string(d.measurement_count) + ", " + d.checksum + " recorded";
  } else if (end.status == "complete") {
    try {
      record.input_period_s = input_period_s;
      ident::validate(record);
    } catch (const std::exception& e) {
      end.status = "failed";
      end.error = std::string("the recorded data is not a valid experiment: ") + e.what();
    }
  }
  return end;
}

std::unique_ptr<AgentRepository> make_sqlite_agent_repository(Store& store) {
  return std::make_unique<SqliteAgentRepository>(store);
}

}  // namespace vvt::server
