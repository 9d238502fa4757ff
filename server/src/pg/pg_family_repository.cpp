#include "pg/pg_family_repository.hpp"

#include "clock.hpp"
#include "pg/pg_rows.hpp"

namespace vvt::server::pg {

namespace {

constexpr const char* kPgFamilyColumns = "id, name, description, nominal_model_id, created_at";

FamilyRecord pg_family_row(const PgResult& r, int i) {
  return {r.int64(i, 0), r.text(i, 1), r.text(i, 2), r.optional_int64(i, 3), r.text(i, 4)};
}

// The family, locked until the transaction ends when for_update: the membership checks below
// then stay true until their update.
std::optional<FamilyRecord> pg_select_family(PgConnection& c, std::int64_t id, bool for_update) {
  auto r = c.query_with(std::string("SELECT ") + kPgFamilyColumns + " FROM families WHERE id = $1" +
                            (for_update ? " FOR UPDATE" : ""),
                        id);
  if (r.rows() == 0) return std::nullopt;
  return pg_family_row(r, 0);
}

bool pg_is_member(PgConnection& c, std::int64_t family_id, std::int64_t model_id) {
  return c.query_with("SELECT 1 FROM models WHERE id = $1 AND family_id = $2 FOR UPDATE", model_id,
                      family_id)
             .rows() > 0;
}

class PgFamilyRepository final : public FamilyRepository {
 public:
  explicit PgFamilyRepository(PgPool& pool) : pool_(pool) {}

  std::optional<FamilyRecord> create(const std::string& name,
                                     const std::string& description) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<FamilyRecord> {
      auto r = c.query_with(std::string("INSERT INTO families(name, description, created_at) "
                                        "VALUES ($1, $2, $3) ON CONFLICT (name) DO NOTHING "
                                        "RETURNING ") +
                                kPgFamilyColumns,
                            name, description, now_iso8601());
      if (r.rows() == 0) return std::nullopt;
      return pg_family_row(r, 0);
    });
  }

  std::optional<FamilyRecord> get(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) { return pg_select_family(c, id, false); });
  }

  bool exists(std::int64_t id) override { return pg_row_exists(pool_, "families", id); }

  Paged<FamilyRecord> list(std::int64_t limit, std::int64_t offset) override {
    return pool_.transaction([&](PgConnection& c) {
      Paged<FamilyRecord> page;
      auto r = c.query_with(std::string("SELECT ") + kPgFamilyColumns +
                                " FROM families ORDER BY id LIMIT $1 OFFSET $2",
                            limit, offset);
      for (int i = 0; i < r.rows(); ++i) page.items.push_back(pg_family_row(r, i));
      page.total = c.query("SELECT count(*) FROM families").int64(0, 0);
      return page;
    });
  }

  Remove remove(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) {
      if (!pg_select_family(c, id, true)) return Remove::not_found;
      if (c.query_with("SELECT count(*) FROM models WHERE family_id = $1", id).int64(0, 0) > 0) {
        return Remove::in_use;
      }
      c.query_with("DELETE FROM families WHERE id = $1", id);
      return Remove::removed;
    });
  }

  AddModel add_model(std::int64_t family_id, std::int64_t model_id) override {
    return pool_.transaction([&](PgConnection& c) {
      if (!pg_select_family(c, family_id, true)) return AddModel{AddModel::no_family};
      // Locked: of two families adding the same model at once, the second finds it taken.
      auto m = c.query_with("SELECT family_id FROM models WHERE id = $1 FOR UPDATE", model_id);
      if (m.rows() == 0) return AddModel{AddModel::no_model};
      if (!m.is_null(0, 0)) {
        if (m.int64(0, 0) == family_id) return AddModel{AddModel::already_member};
        return AddModel{AddModel::in_other_family, m.int64(0, 0)};
      }
      c.query_with("UPDATE models SET family_id = $1 WHERE id = $2", family_id, model_id);
      return AddModel{AddModel::added};
    });
  }

  RemoveModel remove_model(std::int64_t family_id, std::int64_t model_id) override {
    return pool_.transaction([&](PgConnection& c) {
      const auto family = pg_select_family(c, family_id, true);
      if (!family) return RemoveModel::no_family;
      if (!pg_is_member(c, family_id, model_id)) return RemoveModel::not_member;
      if (family->nominal_model_id == model_id) return RemoveModel::is_nominal;
      c.query_with("UPDATE models SET family_id = NULL WHERE id = $1", model_id);
      return RemoveModel::removed;
    });
  }

  SetNominal set_nominal(std::int64_t family_id, std::int64_t model_id) override {
    return pool_.transaction([&](PgConnection& c) {
      if (!pg_select_family(c, family_id, true)) return SetNominal::no_family;
      if (!pg_is_member(c, family_id, model_id)) return SetNominal::not_member;
      c.query_with("UPDATE families SET nominal_model_id = $1 WHERE id = $2", model_id, family_id);
      return SetNominal::set;
    });
  }

 private:
  PgPool& pool_;
};

}  // namespace

std::unique_ptr<FamilyRepository> make_pg_family_repository(PgPool& pool) {
  return std::make_unique<PgFamilyRepository>(pool);
}

}  // namespace vvt::server::pg
