#include "bench_repository.hpp"

#include "clock.hpp"
#include "database.hpp"
#include "sqlite_rows.hpp"

namespace vvt::server {

namespace {

constexpr const char* kBenchColumns =
    "id, name, description, driver, status, operating_point, last_seen_at, created_at";

BenchRecord bench_row(Statement& s) {
  BenchRecord b;
  b.id = s.int64(0);
  b.name = s.text(1);
  b.description = s.text(2);
  b.driver = s.text(3);
  b.status = s.text(4);
  b.operating_point = nlohmann::json::parse(s.text(5));
  b.last_seen_at = s.optional_text(6);
  b.created_at = s.text(7);
  return b;
}

std::optional<BenchRecord> select_bench(Database& db, std::int64_t id) {
  auto s = db.prepare(sql_select(kBenchColumns, " FROM benches WHERE id = ?"));
  s->bind(1, id);
  if (!s->step()) return std::nullopt;
  return bench_row(*s);
}

class SqliteBenchRepository final : public BenchRepository {
 public:
  explicit SqliteBenchRepository(Store& store) : store_(store) {}

  std::optional<BenchRecord> create(const NewBench& b) override {
    return store_.write([&](Database& db) -> std::optional<BenchRecord> {
      Transaction tx(db);  // the name check and the insert, against other writers of the file
      auto dup = db.prepare("SELECT 1 FROM benches WHERE name = ?");
      dup->bind(1, b.name);
      if (dup->step()) return std::nullopt;
      db.prepare(
            "INSERT INTO benches(name, description, driver, agent_token_hash, operating_point, "
            "created_at) VALUES (?, ?, ?, ?, ?, ?)")
          ->bind(1, b.name)
          .bind(2, b.description)
          .bind(3, b.driver)
          .bind(4, b.agent_token_hash)
          .bind(5, b.operating_point.dump())
          .bind(6, now_iso8601())
          .run();
      auto out = select_bench(db, db.last_insert_rowid());
      tx.commit();
      return out;
    });
  }

  Paged<BenchRecord> list(std::int64_t limit, std::int64_t offset) override {
    return store_.read([&](Database& db) {
      Paged<BenchRecord> page;
      auto s = db.prepare(sql_select(kBenchColumns, " FROM benches ORDER BY id LIMIT ? OFFSET ?"));
      s->bind(1, limit).bind(2, offset);
      while (s->step()) page.items.push_back(bench_row(*s));
      auto c = db.prepare("SELECT COUNT(*) FROM benches");
      c->step();
      page.total = c->int64(0);
      return page;
    });
  }

  std::optional<BenchRecord> get(std::int64_t id) override {
    return store_.read([&](Database& db) { return select_bench(db, id); });
  }

  bool exists(std::int64_t id) override { return row_exists(store_, "benches", id); }

  std::optional<BenchRecord> set_agent_token_hash(std::int64_t id,
                                                  const std::string& hash) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      db.prepare("UPDATE benches SET agent_token_hash = ? WHERE id = ?")
          ->bind(1, hash)
          .bind(2, id)
          .run();
      auto out = select_bench(db, id);
      tx.commit();
      return out;
    });
  }

  Remove remove(std::int64_t id) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      if (!row_exists(db, "benches", id)) return Remove::not_found;
      auto used = db.prepare(
          "SELECT (SELECT COUNT(*) FROM experiments WHERE bench_id = ?1) + (SELECT COUNT(*) FROM "
          "deployments WHERE bench_id = ?1)");
      used->bind(1, id);
      used->step();
      if (used->int64(0) > 0) return Remove::in_use;
      db.prepare("DELETE FROM benches WHERE id = ?")->bind(1, id).run();
      tx.commit();
      return Remove::removed;
    });
  }

 private:
  Store& store_;
};

}  // namespace

std::unique_ptr<BenchRepository> make_sqlite_bench_repository(Store& store) {
  return std::make_unique<SqliteBenchRepository>(store);
}

}  // namespace vvt::server
