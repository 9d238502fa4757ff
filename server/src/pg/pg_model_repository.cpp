#include "pg/pg_model_repository.hpp"

#include "clock.hpp"
#include "pg/pg_rows.hpp"

namespace vvt::server::pg {

namespace {

constexpr const char* kPgModelColumns =
    "id, name, kind, source, experiment_id, family_id, rpm, oil_psi, oil_temp_c, created_at, body, "
    "job_id";
constexpr const char* kPgModelColumnsWithoutBody =
    "id, name, kind, source, experiment_id, family_id, rpm, oil_psi, oil_temp_c, created_at, "
    "''::text, job_id";

ModelRecord pg_model_row(const PgResult& r, int i) {
  ModelRecord m;
  m.id = r.int64(i, 0);
  m.name = r.text(i, 1);
  m.kind = r.text(i, 2);
  m.source = r.text(i, 3);
  m.experiment_id = r.optional_int64(i, 4);
  m.family_id = r.optional_int64(i, 5);
  m.rpm = r.optional_real(i, 6);
  m.oil_psi = r.optional_real(i, 7);
  m.oil_temp_c = r.optional_real(i, 8);
  m.created_at = r.text(i, 9);
  m.body = r.text(i, 10);
  m.job_id = r.optional_int64(i, 11);
  return m;
}

class PgModelRepository final : public ModelRepository {
 public:
  explicit PgModelRepository(PgPool& pool) : pool_(pool) {}

  std::int64_t insert(const NewModel& m) override {
    // The row's members are added when the model is read; the body must not carry them.
    nlohmann::json body = m.body;
    for (const char* key : {"id", "name", "kind", "source", "experiment_id", "family_id", "job_id",
                            "operating_point", "created_at"}) {
      body.erase(key);
    }
    return pool_.transaction([&](PgConnection& c) {
      const PgParam params[] = {m.name,      m.kind,        m.source,  m.experiment_id,
                                m.family_id, m.rpm,         m.oil_psi, m.oil_temp_c,
                                body.dump(), now_iso8601(), m.job_id};
      return c
          .query(
              "INSERT INTO models(name, kind, source, experiment_id, family_id, rpm, oil_psi, "
              "oil_temp_c, body, created_at, job_id) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, "
              "$9, $10, $11) RETURNING id",
              params)
          .int64(0, 0);
    });
  }

  std::optional<ModelRecord> get(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<ModelRecord> {
      auto r =
          c.query_with(std::string("SELECT ") + kPgModelColumns + " FROM models WHERE id = $1", id);
      if (r.rows() == 0) return std::nullopt;
      return pg_model_row(r, 0);
    });
  }

  bool exists(std::int64_t id) override { return pg_row_exists(pool_, "models", id); }

  Paged<ModelRecord> list(std::optional<std::int64_t> family_id,
                          std::optional<std::int64_t> experiment_id, std::int64_t limit,
                          std::int64_t offset) override {
    static constexpr const char* kWhere =
        " FROM models WHERE ($1::bigint IS NULL OR family_id = $1) AND ($2::bigint IS NULL OR "
        "experiment_id = $2)";
    return pool_.transaction([&](PgConnection& c) {
      Paged<ModelRecord> page;
      auto r = c.query_with(
          std::string("SELECT ") + kPgModelColumns + kWhere + " ORDER BY id LIMIT $3 OFFSET $4",
          family_id, experiment_id, limit, offset);
      for (int i = 0; i < r.rows(); ++i) page.items.push_back(pg_model_row(r, i));
      page.total = c.query_with(std::string("SELECT count(*)") + kWhere, family_id, experiment_id)
                       .int64(0, 0);
      return page;
    });
  }

  std::vector<ModelRecord> in_family(std::int64_t family_id, bool with_body) override {
    return pool_.transaction([&](PgConnection& c) {
      std::vector<ModelRecord> out;
      // NULLS FIRST: SQLite's order, where NULL sorts before every number.
      auto r = c.query_with(
          std::string("SELECT ") + (with_body ? kPgModelColumns : kPgModelColumnsWithoutBody) +
              " FROM models WHERE family_id = $1 ORDER BY rpm NULLS FIRST, oil_psi NULLS FIRST, id",
          family_id);
      for (int i = 0; i < r.rows(); ++i) out.push_back(pg_model_row(r, i));
      return out;
    });
  }

  Remove remove(std::int64_t id) override {
    return pg_remove_restricted<Remove>(pool_, "models", id);
  }

 private:
  PgPool& pool_;
};

}  // namespace

std::unique_ptr<ModelRepository> make_pg_model_repository(PgPool& pool) {
  return std::make_unique<PgModelRepository>(pool);
}

}  // namespace vvt::server::pg
