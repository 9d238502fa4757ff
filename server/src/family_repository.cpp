#include "family_repository.hpp"

#include "clock.hpp"
#include "database.hpp"
#include "sqlite_rows.hpp"

namespace vvt::server {

namespace {

constexpr const char* kFamilyColumns = "id, name, description, nominal_model_id, created_at";

FamilyRecord family_row(Statement& s) {
  return {s.int64(0), s.text(1), s.text(2), s.optional_int64(3), s.text(4)};
}

std::optional<FamilyRecord> select_family(Database& db, std::int64_t id) {
  auto s = db.prepare(sql_select(kFamilyColumns, " FROM families WHERE id = ?"));
  s->bind(1, id);
  if (!s->step()) return std::nullopt;
  return family_row(*s);
}

bool is_member(Database& db, std::int64_t family_id, std::int64_t model_id) {
  auto m = db.prepare("SELECT 1 FROM models WHERE id = ? AND family_id = ?");
  m->bind(1, model_id).bind(2, family_id);
  return m->step();
}

class SqliteFamilyRepository final : public FamilyRepository {
 public:
  explicit SqliteFamilyRepository(Store& store) : store_(store) {}

  std::optional<FamilyRecord> create(const std::string& name,
                                     const std::string& description) override {
    return store_.write([&](Database& db) -> std::optional<FamilyRecord> {
      Transaction tx(db);
      auto dup = db.prepare("SELECT 1 FROM families WHERE name = ?");
      dup->bind(1, name);
      if (dup->step()) return std::nullopt;
      db.prepare("INSERT INTO families(name, description, created_at) VALUES (?, ?, ?)")
          ->bind(1, name)
          .bind(2, description)
          .bind(3, now_iso8601())
          .run();
      auto out = select_family(db, db.last_insert_rowid());
      tx.commit();
      return out;
    });
  }

  std::optional<FamilyRecord> get(std::int64_t id) override {
    return store_.read([&](Database& db) { return select_family(db, id); });
  }

  bool exists(std::int64_t id) override {
    return store_.read([&](Database& db) { return row_exists(db, "families", id); });
  }

  Paged<FamilyRecord> list(std::int64_t limit, std::int64_t offset) override {
    return store_.read([&](Database& db) {
      Paged<FamilyRecord> page;
      auto s =
          db.prepare(sql_select(kFamilyColumns, " FROM families ORDER BY id LIMIT ? OFFSET ?"));
      s->bind(1, limit).bind(2, offset);
      while (s->step()) page.items.push_back(family_row(*s));
      auto c = db.prepare("SELECT COUNT(*) FROM families");
      c->step();
      page.total = c->int64(0);
      return page;
    });
  }

  Remove remove(std::int64_t id) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      if (!row_exists(db, "families", id)) return Remove::not_found;
      auto c = db.prepare("SELECT COUNT(*) FROM models WHERE family_id = ?");
      c->bind(1, id);
      c->step();
      if (c->int64(0) > 0) return Remove::in_use;
      db.prepare("DELETE FROM families WHERE id = ?")->bind(1, id).run();
      tx.commit();
      return Remove::removed;
    });
  }

  AddModel add_model(std::int64_t family_id, std::int64_t model_id) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      if (!row_exists(db, "families", family_id)) return AddModel{AddModel::no_family};
      auto m = db.prepare("SELECT family_id FROM models WHERE id = ?");
      m->bind(1, model_id);
      if (!m->step()) return AddModel{AddModel::no_model};
      if (!m->is_null(0)) {
        if (m->int64(0) == family_id) return AddModel{AddModel::already_member};
        return AddModel{AddModel::in_other_family, m->int64(0)};
      }
      db.prepare("UPDATE models SET family_id = ? WHERE id = ?")
          ->bind(1, family_id)
          .bind(2, model_id)
          .run();
      tx.commit();
      return AddModel{AddModel::added};
    });
  }

  RemoveModel remove_model(std::int64_t family_id, std::int64_t model_id) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      const auto family = select_family(db, family_id);
      if (!family) return RemoveModel::no_family;
      if (!is_member(db, family_id, model_id)) return RemoveModel::not_member;
      if (family->nominal_model_id == model_id) return RemoveModel::is_nominal;
      db.prepare("UPDATE models SET family_id = NULL WHERE id = ?")->bind(1, model_id).run();
      tx.commit();
      return RemoveModel::removed;
    });
  }

  SetNominal set_nominal(std::int64_t family_id, std::int64_t model_id) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      if (!row_exists(db, "families", family_id)) return SetNominal::no_family;
      if (!is_member(db, family_id, model_id)) return SetNominal::not_member;
      db.prepare("UPDATE families SET nominal_model_id = ? WHERE id = ?")
          ->bind(1, model_id)
          .bind(2, family_id)
          .run();
      tx.commit();
      return SetNominal::set;
    });
  }

 private:
  Store& store_;
};

}  // namespace

std::unique_ptr<FamilyRepository> make_sqlite_family_repository(Store& store) {
  return std::make_unique<SqliteFamilyRepository>(store);
}

}  // namespace vvt::server
