#include "model_repository.hpp"

#include "clock.hpp"
#include "database.hpp"
#include "sqlite_rows.hpp"

namespace vvt::server {

namespace {

constexpr const char* kModelColumns =
    "id, name, kind, source, experiment_id, family_id, rpm, oil_psi, oil_temp_c, created_at, body, "
    "job_id";
constexpr const char* kModelColumnsWithoutBody =
    "id, name, kind, source, experiment_id, family_id, rpm, oil_psi, oil_temp_c, created_at, '', "
    "job_id";

ModelRecord model_row(Statement& s) {
  ModelRecord m;
  m.id = s.int64(0);
  m.name = s.text(1);
  m.kind = s.text(2);
  m.source = s.text(3);
  m.experiment_id = s.optional_int64(4);
  m.family_id = s.optional_int64(5);
  m.rpm = s.optional_real(6);
  m.oil_psi = s.optional_real(7);
  m.oil_temp_c = s.optional_real(8);
  m.created_at = s.text(9);
  m.body = s.text(10);
  m.job_id = s.optional_int64(11);
  return m;
}

class SqliteModelRepository final : public ModelRepository {
 public:
  explicit SqliteModelRepository(Store& store) : store_(store) {}

  std::int64_t insert(const NewModel& m) override {
    // The row's members are added when the model is read; the body must not carry them.
    nlohmann::json body = m.body;
    for (const char* key : {"id", "name", "kind", "source", "experiment_id", "family_id", "job_id",
                            "operating_point", "created_at"}) {
      body.erase(key);
    }
    return store_.write([&](Database& db) {
      db.prepare(
            "INSERT INTO models(name, kind, source, experiment_id, family_id, rpm, oil_psi, "
            "oil_temp_c, body, created_at, job_id) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
          ->bind(1, m.name)
          .bind(2, m.kind)
          .bind(3, m.source)
          .bind(4, m.experiment_id)
          .bind(5, m.family_id)
          .bind(6, m.rpm)
          .bind(7, m.oil_psi)
          .bind(8, m.oil_temp_c)
          .bind(9, body.dump())
          .bind(10, now_iso8601())
          .bind(11, m.job_id)
          .run();
      return db.last_insert_rowid();
    });
  }

  std::optional<ModelRecord> get(std::int64_t id) override {
    return store_.read([&](Database& db) -> std::optional<ModelRecord> {
      auto s = db.prepare(sql_select(kModelColumns, " FROM models WHERE id = ?"));
      s->bind(1, id);
      if (!s->step()) return std::nullopt;
      return model_row(*s);
    });
  }

  bool exists(std::int64_t id) override { return row_exists(store_, "models", id); }

  Paged<ModelRecord> list(std::optional<std::int64_t> family_id,
                          std::optional<std::int64_t> experiment_id, std::int64_t limit,
                          std::int64_t offset) override {
    static constexpr const char* kWhere =
        " FROM models WHERE (?1 IS NULL OR family_id = ?1) AND (?2 IS NULL OR experiment_id = ?2)";
    return store_.read([&](Database& db) {
      Paged<ModelRecord> page;
      auto s = db.prepare(
          sql_select(kModelColumns, std::string(kWhere) + " ORDER BY id LIMIT ?3 OFFSET ?4"));
      s->bind(1, family_id).bind(2, experiment_id).bind(3, limit).bind(4, offset);
      while (s->step()) page.items.push_back(model_row(*s));
      auto c = db.prepare(std::string("SELECT COUNT(*)") + kWhere);
      c->bind(1, family_id).bind(2, experiment_id);
      c->step();
      page.total = c->int64(0);
      return page;
    });
  }

  std::vector<ModelRecord> in_family(std::int64_t family_id, bool with_body) override {
    return store_.read([&](Database& db) {
      std::vector<ModelRecord> out;
      auto s = db.prepare(sql_select(with_body ? kModelColumns : kModelColumnsWithoutBody,
                                     " FROM models WHERE family_id = ? ORDER BY rpm, oil_psi, id"));
      s->bind(1, family_id);
      while (s->step()) out.push_back(model_row(*s));
      return out;
    });
  }

  Remove remove(std::int64_t id) override {
    return remove_restricted<Remove>(store_, "models", id);
  }

 private:
  Store& store_;
};

}  // namespace

std::unique_ptr<ModelRepository> make_sqlite_model_repository(Store& store) {
  return std::make_unique<SqliteModelRepository>(store);
}

}  // namespace vvt::server
