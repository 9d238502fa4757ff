#include "controller_repository.hpp"

#include "clock.hpp"
#include "database.hpp"
#include "sqlite_rows.hpp"

namespace vvt::server {

namespace {

constexpr const char* kControllerColumns =
    "id, name, kind, source, model_id, body, created_at, job_id";

ControllerRecord controller_row(Statement& s) {
  return {s.int64(0),          s.text(1), s.text(2), s.text(3),
          s.optional_int64(4), s.text(5), s.text(6), s.optional_int64(7)};
}

class SqliteControllerRepository final : public ControllerRepository {
 public:
  explicit SqliteControllerRepository(Store& store) : store_(store) {}

  std::int64_t insert(const NewController& c) override {
    return store_.write([&](Database& db) {
      db.prepare(
            "INSERT INTO controllers(name, kind, source, model_id, body, created_at, job_id) "
            "VALUES "
            "(?, ?, ?, ?, ?, ?, ?)")
          ->bind(1, c.name)
          .bind(2, c.kind)
          .bind(3, c.source)
          .bind(4, c.model_id)
          .bind(5, c.body.dump())
          .bind(6, now_iso8601())
          .bind(7, c.job_id)
          .run();
      return db.last_insert_rowid();
    });
  }

  std::optional<ControllerRecord> get(std::int64_t id) override {
    return store_.read([&](Database& db) -> std::optional<ControllerRecord> {
      auto s = db.prepare(sql_select(kControllerColumns, " FROM controllers WHERE id = ?"));
      s->bind(1, id);
      if (!s->step()) return std::nullopt;
      return controller_row(*s);
    });
  }

  bool exists(std::int64_t id) override { return row_exists(store_, "controllers", id); }

  Paged<ControllerRecord> list(std::optional<std::int64_t> model_id, std::int64_t limit,
                               std::int64_t offset) override {
    return store_.read([&](Database& db) {
      Paged<ControllerRecord> page;
      auto s = db.prepare(sql_select(kControllerColumns,
                                     " FROM controllers WHERE (?1 IS NULL OR model_id = ?1) ORDER "
                                     "BY id LIMIT ?2 OFFSET ?3"));
      s->bind(1, model_id).bind(2, limit).bind(3, offset);
      while (s->step()) page.items.push_back(controller_row(*s));
      auto c = db.prepare("SELECT COUNT(*) FROM controllers WHERE (?1 IS NULL OR model_id = ?1)");
      c->bind(1, model_id);
      c->step();
      page.total = c->int64(0);
      return page;
    });
  }

  Remove remove(std::int64_t id) override {
    return remove_restricted<Remove>(store_, "controllers", id);
  }

 private:
  Store& store_;
};

}  // namespace

std::unique_ptr<ControllerRepository> make_sqlite_controller_repository(Store& store) {
  return std::make_unique<SqliteControllerRepository>(store);
}

}  // namespace vvt::server
