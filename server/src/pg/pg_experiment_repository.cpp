#include "pg/pg_experiment_repository.hpp"

#include "clock.hpp"
#include "pg/pg_rows.hpp"
#include "pg/pg_sample_chunks.hpp"

namespace vvt::server::pg {

namespace {

constexpr const char* kPgExperimentColumns =
    "id, bench_id, kind, name, status, input_period_s, kp, rpm, oil_psi, oil_temp_c, metadata, "
    "config, tick_count, measurement_count, created_at, started_at, finished_at, error, "
    "agent_checksum";

ExperimentRecord pg_experiment_row(const PgResult& r, int i) {
  ExperimentRecord e;
  e.id = r.int64(i, 0);
  e.bench_id = r.optional_int64(i, 1);
  e.kind = r.text(i, 2);
  e.name = r.text(i, 3);
  e.status = r.text(i, 4);
  e.input_period_s = r.real(i, 5);
  e.kp = r.optional_real(i, 6);
  e.rpm = r.optional_real(i, 7);
  e.oil_psi = r.optional_real(i, 8);
  e.oil_temp_c = r.optional_real(i, 9);
  e.metadata = nlohmann::json::parse(r.text(i, 10));
  e.config = nlohmann::json::parse(r.text(i, 11));
  e.tick_count = r.int64(i, 12);
  e.measurement_count = r.int64(i, 13);
  e.created_at = r.text(i, 14);
  e.started_at = r.optional_text(i, 15);
  e.finished_at = r.optional_text(i, 16);
  e.error = r.optional_text(i, 17);
  e.agent_checksum = r.optional_text(i, 18);
  return e;
}

class PgExperimentRepository final : public ExperimentRepository {
 public:
  explicit PgExperimentRepository(PgPool& pool) : pool_(pool) {}

  std::int64_t import(const std::string& name, std::optional<std::int64_t> bench_id,
                      const api::ExperimentCsv& csv) override {
    return pool_.transaction([&](PgConnection& c) {
      const std::string now = now_iso8601();
      const auto& m = csv.metadata;
      const PgParam params[] = {bench_id,
                                name,
                                csv.record.input_period_s,
                                m.kp,
                                m.rpm,
                                m.oil_psi,
                                m.oil_temp_c,
                                metadata_to_json(m).dump(),
                                static_cast<std::int64_t>(csv.record.r.size()),
                                static_cast<std::int64_t>(csv.record.y.size()),
                                now,
                                now};
      const auto id = c.query(
                           "INSERT INTO experiments(bench_id, kind, name, status, "
                           "input_period_s, kp, rpm, oil_psi, oil_temp_c, metadata, tick_count, "
                           "measurement_count, created_at, finished_at) VALUES ($1, 'import', "
                           "$2, 'complete', $3, $4, $5, $6, $7, $8, $9, $10, $11, $12) "
                           "RETURNING id",
                           params)
                          .int64(0, 0);
      pg_insert_samples(c, id, csv.record);
      return id;
    });
  }

  std::optional<ExperimentRecord> get(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<ExperimentRecord> {
      auto r = c.query_with(
          std::string("SELECT ") + kPgExperimentColumns + " FROM experiments WHERE id = $1", id);
      if (r.rows() == 0) return std::nullopt;
      return pg_experiment_row(r, 0);
    });
  }

  bool exists(std::int64_t id) override { return pg_row_exists(pool_, "experiments", id); }

  Paged<ExperimentRecord> list(const ExperimentFilter& f, std::int64_t limit,
                               std::int64_t offset) override {
    // Timestamps compare byte by byte (COLLATE "C"), as SQLite compares text, whatever the
    // database's collation.
    static constexpr const char* kWhere =
        " FROM experiments WHERE ($1::bigint IS NULL OR bench_id = $1) AND ($2::text IS NULL OR "
        "kind = $2) AND ($3::text IS NULL OR status = $3) AND ($4::float8 IS NULL OR rpm >= $4) "
        "AND ($5::float8 IS NULL OR rpm <= $5) AND ($6::text IS NULL OR created_at COLLATE \"C\" "
        ">= $6) AND ($7::text IS NULL OR created_at COLLATE \"C\" < $7)";
    return pool_.transaction([&](PgConnection& c) {
      const PgParam params[] = {f.bench_id,      f.kind,           f.status, f.rpm_min, f.rpm_max,
                                f.created_after, f.created_before, limit,    offset};
      Paged<ExperimentRecord> page;
      auto r = c.query(std::string("SELECT ") + kPgExperimentColumns + kWhere +
                           " ORDER BY id LIMIT $8 OFFSET $9",
                       params);
      for (int i = 0; i < r.rows(); ++i) page.items.push_back(pg_experiment_row(r, i));
      page.total =
          c.query(std::string("SELECT count(*)") + kWhere, std::span(params).first(7)).int64(0, 0);
      return page;
    });
  }

  std::optional<StoredExperiment> load(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<StoredExperiment> {
      auto r = c.query_with("SELECT input_period_s, metadata FROM experiments WHERE id = $1", id);
      if (r.rows() == 0) return std::nullopt;
      StoredExperiment e;
      e.id = id;
      e.record.input_period_s = r.real(0, 0);
      e.metadata = metadata_from_json(nlohmann::json::parse(r.text(0, 1)));
      pg_load_samples(c, id, e.record);
      return e;
    });
  }

  Remove remove(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) {
      // Locked, so that a model identified from it meanwhile waits (its foreign key check).
      if (!pg_row_exists(c, "experiments", id, true)) return Remove::not_found;
      if (c.query_with("SELECT count(*) FROM models WHERE experiment_id = $1", id).int64(0, 0) >
          0) {
        return Remove::in_use;
      }
      c.query_with("DELETE FROM experiments WHERE id = $1", id);  // chunks cascade
      return Remove::removed;
    });
  }

 private:
  PgPool& pool_;
};

}  // namespace

std::unique_ptr<ExperimentRepository> make_pg_experiment_repository(PgPool& pool) {
  return std::make_unique<PgExperimentRepository>(pool);
}

}  // namespace vvt::server::pg
