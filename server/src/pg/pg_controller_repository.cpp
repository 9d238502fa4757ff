#include "pg/pg_controller_repository.hpp"

#include "clock.hpp"
#include "pg/pg_rows.hpp"

namespace vvt::server::pg {

namespace {

constexpr const char* kPgControllerColumns =
    "id, name, kind, source, model_id, body, created_at, job_id";

ControllerRecord pg_controller_row(const PgResult& r, int i) {
  return {r.int64(i, 0),          r.text(i, 1), r.text(i, 2), r.text(i, 3),
          r.optional_int64(i, 4), r.text(i, 5), r.text(i, 6), r.optional_int64(i, 7)};
}

class PgControllerRepository final : public ControllerRepository {
 public:
  explicit PgControllerRepository(PgPool& pool) : pool_(pool) {}

  std::int64_t insert(const NewController& n) override {
    return pool_.transaction([&](PgConnection& c) {
      return c
          .query_with(
              "INSERT INTO controllers(name, kind, source, model_id, body, created_at, "
              "job_id) VALUES ($1, $2, $3, $4, $5, $6, $7) RETURNING id",
              n.name, n.kind, n.source, n.model_id, n.body.dump(), now_iso8601(), n.job_id)
          .int64(0, 0);
    });
  }

  std::optional<ControllerRecord> get(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<ControllerRecord> {
      auto r = c.query_with(
          std::string("SELECT ") + kPgControllerColumns + " FROM controllers WHERE id = $1", id);
      if (r.rows() == 0) return std::nullopt;
      return pg_controller_row(r, 0);
    });
  }

  bool exists(std::int64_t id) override { return pg_row_exists(pool_, "controllers", id); }

  Paged<ControllerRecord> list(std::optional<std::int64_t> model_id, std::int64_t limit,
                               std::int64_t offset) override {
    static constexpr const char* kWhere =
        " FROM controllers WHERE ($1::bigint IS NULL OR model_id = $1)";
    return pool_.transaction([&](PgConnection& c) {
      Paged<ControllerRecord> page;
      auto r = c.query_with(std::string("SELECT ") + kPgControllerColumns + kWhere +
                                " ORDER BY id LIMIT $2 OFFSET $3",
                            model_id, limit, offset);
      for (int i = 0; i < r.rows(); ++i) page.items.push_back(pg_controller_row(r, i));
      page.total = c.query_with(std::string("SELECT count(*)") + kWhere, model_id).int64(0, 0);
      return page;
    });
  }

  Remove remove(std::int64_t id) override {
    return pg_remove_restricted<Remove>(pool_, "controllers", id);
  }

 private:
  PgPool& pool_;
};

}  // namespace

std::unique_ptr<ControllerRepository> make_pg_controller_repository(PgPool& pool) {
  return std::make_unique<PgControllerRepository>(pool);
}

}  // namespace vvt::server::pg
