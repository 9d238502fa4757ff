#include "experiment_repository.hpp"

#include "clock.hpp"
#include "database.hpp"
#include "sample_chunks.hpp"
#include "sqlite_rows.hpp"

namespace vvt::server {

using nlohmann::json;

json metadata_to_json(const api::ExperimentMetadata& m) {
  json j = json::object();
  if (m.input_period_s) j["input_period_s"] = *m.input_period_s;
  if (m.kp) j["kp"] = *m.kp;
  if (m.rpm) j["rpm"] = *m.rpm;
  if (m.oil_psi) j["oil_psi"] = *m.oil_psi;
  if (m.oil_temp_c) j["oil_temp_c"] = *m.oil_temp_c;
  if (m.bench) j["bench"] = *m.bench;
  if (!m.other.empty()) j["other"] = m.other;
  return j;
}

api::ExperimentMetadata metadata_from_json(const json& j) {
  api::ExperimentMetadata m;
  auto number = [&](const char* key, std::optional<double>& out) {
    if (j.contains(key)) out = j.at(key).get<double>();
  };
  number("input_period_s", m.input_period_s);
  number("kp", m.kp);
  number("rpm", m.rpm);
  number("oil_psi", m.oil_psi);
  number("oil_temp_c", m.oil_temp_c);
  if (j.contains("bench")) m.bench = j.at("bench").get<std::string>();
  if (j.contains("other")) m.other = j.at("other").get<std::map<std::string, std::string>>();
  return m;
}

namespace {

constexpr const char* kExperimentColumns =
    "id, bench_id, kind, name, status, input_period_s, kp, rpm, oil_psi, oil_temp_c, metadata, "
    "config, tick_count, measurement_count, created_at, started_at, finished_at, error, "
    "agent_checksum";

ExperimentRecord experiment_row(Statement& s) {
  ExperimentRecord e;
  e.id = s.int64(0);
  e.bench_id = s.optional_int64(1);
  e.kind = s.text(2);
  e.name = s.text(3);
  e.status = s.text(4);
  e.input_period_s = s.real(5);
  e.kp = s.optional_real(6);
  e.rpm = s.optional_real(7);
  e.oil_psi = s.optional_real(8);
  e.oil_temp_c = s.optional_real(9);
  e.metadata = json::parse(s.text(10));
  e.config = json::parse(s.text(11));
  e.tick_count = s.int64(12);
  e.measurement_count = s.int64(13);
  e.created_at = s.text(14);
  e.started_at = s.optional_text(15);
  e.finished_at = s.optional_text(16);
  e.error = s.optional_text(17);
  e.agent_checksum = s.optional_text(18);
  return e;
}

class SqliteExperimentRepository final : public ExperimentRepository {
 public:
  explicit SqliteExperimentRepository(Store& store) : store_(store) {}

  std::int64_t import(const std::string& name, std::optional<std::int64_t> bench_id,
                      const api::ExperimentCsv& csv) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      const std::string now = now_iso8601();
      const auto& m = csv.metadata;
      db.prepare(
            "INSERT INTO experiments(bench_id, kind, name, status, input_period_s, kp, rpm, "
            "oil_psi, oil_temp_c, metadata, tick_count, measurement_count, created_at, "
            "finished_at) VALUES (?, 'import', ?, 'complete', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
          ->bind(1, bench_id)
          .bind(2, name)
          .bind(3, csv.record.input_period_s)
          .bind(4, m.kp)
          .bind(5, m.rpm)
          .bind(6, m.oil_psi)
          .bind(7, m.oil_temp_c)
          .bind(8, metadata_to_json(m).dump())
          .bind(9, static_cast<std::int64_t>(csv.record.r.size()))
          .bind(10, static_cast<std::int64_t>(csv.record.y.size()))
          .bind(11, now)
          .bind(12, now)
          .run();
      const auto id = db.last_insert_rowid();
      insert_samples(db, id, csv.record);
      tx.commit();
      return id;
    });
  }

  std::optional<ExperimentRecord> get(std::int64_t id) override {
    return store_.read([&](Database& db) -> std::optional<ExperimentRecord> {
      auto s = db.prepare(sql_select(kExperimentColumns, " FROM experiments WHERE id = ?"));
      s->bind(1, id);
      if (!s->step()) return std::nullopt;
      return experiment_row(*s);
    });
  }

  bool exists(std::int64_t id) override { return row_exists(store_, "experiments", id); }

  Paged<ExperimentRecord> list(const ExperimentFilter& f, std::int64_t limit,
                               std::int64_t offset) override {
    static constexpr const char* kWhere =
        " FROM experiments WHERE (?1 IS NULL OR bench_id = ?1) AND (?2 IS NULL OR kind = ?2) AND "
        "(?3 IS NULL OR status = ?3) AND (?4 IS NULL OR rpm >= ?4) AND (?5 IS NULL OR rpm <= ?5) "
        "AND (?6 IS NULL OR created_at >= ?6) AND (?7 IS NULL OR created_at < ?7)";
    return store_.read([&](Database& db) {
      const auto bind_filters = [&](Statement& s) {
        s.bind(1, f.bench_id).bind(2, f.kind).bind(3, f.status).bind(4, f.rpm_min);
        s.bind(5, f.rpm_max).bind(6, f.created_after).bind(7, f.created_before);
      };
      Paged<ExperimentRecord> page;
      auto s = db.prepare(
          sql_select(kExperimentColumns, std::string(kWhere) + " ORDER BY id LIMIT ?8 OFFSET ?9"));
      bind_filters(*s);
      s->bind(8, limit).bind(9, offset);
      while (s->step()) page.items.push_back(experiment_row(*s));
      auto c = db.prepare(std::string("SELECT COUNT(*)") + kWhere);
      bind_filters(*c);
      c->step();
      page.total = c->int64(0);
      return page;
    });
  }

  std::optional<StoredExperiment> load(std::int64_t id) override {
    return store_.read([&](Database& db) -> std::optional<StoredExperiment> {
      StoredExperiment e;
      e.id = id;
      {
        auto s = db.prepare("SELECT input_period_s, metadata FROM experiments WHERE id = ?");
        s->bind(1, id);
        if (!s->step()) return std::nullopt;
        e.record.input_period_s = s->real(0);
        e.metadata = metadata_from_json(json::parse(s->text(1)));
      }
      load_samples(db, id, e.record);
      return e;
    });
  }

  Remove remove(std::int64_t id) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      if (!row_exists(db, "experiments", id)) return Remove::not_found;
      auto used = db.prepare("SELECT COUNT(*) FROM models WHERE experiment_id = ?");
      used->bind(1, id);
      used->step();
      if (used->int64(0) > 0) return Remove::in_use;
      db.prepare("DELETE FROM experiments WHERE id = ?")->bind(1, id).run();  // chunks cascade
      tx.commit();
      return Remove::removed;
    });
  }

 private:
  Store& store_;
};

}  // namespace

std::unique_ptr<ExperimentRepository> make_sqlite_experiment_repository(Store& store) {
  return std::make_unique<SqliteExperimentRepository>(store);
}

}  // namespace vvt::server
