#include "pg/pg_bench_repository.hpp"

#include "clock.hpp"
#include "pg/pg_rows.hpp"

namespace vvt::server::pg {

namespace {

constexpr const char* kPgBenchColumns =
    "id, name, description, driver, status, operating_point, last_seen_at, created_at";

BenchRecord pg_bench_row(const PgResult& r, int i) {
  BenchRecord b;
  b.id = r.int64(i, 0);
  b.name = r.text(i, 1);
  b.description = r.text(i, 2);
  b.driver = r.text(i, 3);
  b.status = r.text(i, 4);
  b.operating_point = nlohmann::json::parse(r.text(i, 5));
  b.last_seen_at = r.optional_text(i, 6);
  b.created_at = r.text(i, 7);
  return b;
}

class PgBenchRepository final : public BenchRepository {
 public:
  explicit PgBenchRepository(PgPool& pool) : pool_(pool) {}

  std::optional<BenchRecord> create(const NewBench& b) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<BenchRecord> {
      // ON CONFLICT on the name alone: of two creations at once one gets nullopt, and a clash on
      // the agent token hash still fails as a constraint (as on SQLite).
      auto r = c.query_with(
          std::string("INSERT INTO benches(name, description, driver, agent_token_hash, "
                      "operating_point, created_at) VALUES ($1, $2, $3, $4, $5, $6) ON CONFLICT "
                      "(name) DO NOTHING RETURNING ") +
              kPgBenchColumns,
          b.name, b.description, b.driver, b.agent_token_hash, b.operating_point.dump(),
          now_iso8601());
      if (r.rows() == 0) return std::nullopt;
      return pg_bench_row(r, 0);
    });
  }

  Paged<BenchRecord> list(std::int64_t limit, std::int64_t offset) override {
    return pool_.transaction([&](PgConnection& c) {
      Paged<BenchRecord> page;
      auto r = c.query_with(
          std::string("SELECT ") + kPgBenchColumns + " FROM benches ORDER BY id LIMIT $1 OFFSET $2",
          limit, offset);
      for (int i = 0; i < r.rows(); ++i) page.items.push_back(pg_bench_row(r, i));
      page.total = c.query("SELECT count(*) FROM benches").int64(0, 0);
      return page;
    });
  }

  std::optional<BenchRecord> get(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<BenchRecord> {
      auto r = c.query_with(
          std::string("SELECT ") + kPgBenchColumns + " FROM benches WHERE id = $1", id);
      if (r.rows() == 0) return std::nullopt;
      return pg_bench_row(r, 0);
    });
  }

  bool exists(std::int64_t id) override { return pg_row_exists(pool_, "benches", id); }

  std::optional<BenchRecord> set_agent_token_hash(std::int64_t id,
                                                  const std::string& hash) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<BenchRecord> {
      auto r = c.query_with(std::string("UPDATE benches SET agent_token_hash = $1 WHERE id = $2 "
                                        "RETURNING ") +
                                kPgBenchColumns,
                            hash, id);
      if (r.rows() == 0) return std::nullopt;
      return pg_bench_row(r, 0);
    });
  }

  Remove remove(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) {
      // The row lock makes an experiment or deployment being inserted for it (whose foreign key
      // check locks the row too) wait, so the count below stays true until the delete.
      if (!pg_row_exists(c, "benches", id, true)) return Remove::not_found;
      auto used = c.query_with(
          "SELECT (SELECT count(*) FROM experiments WHERE bench_id = $1) + (SELECT count(*) FROM "
          "deployments WHERE bench_id = $1)",
          id);
      if (used.int64(0, 0) > 0) return Remove::in_use;
      c.query_with("DELETE FROM benches WHERE id = $1", id);
      return Remove::removed;
    });
  }

 private:
  PgPool& pool_;
};

}  // namespace

std::unique_ptr<BenchRepository> make_pg_bench_repository(PgPool& pool) {
  return std::make_unique<PgBenchRepository>(pool);
}

}  // namespace vvt::server::pg
