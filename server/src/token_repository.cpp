#include "token_repository.hpp"

#include "clock.hpp"
#include "database.hpp"

namespace vvt::server {

namespace {

constexpr const char* kTokenColumns = "id, name, role, created_at, revoked_at";

TokenRecord token_row(Statement& s) {
  return {s.int64(0), s.text(1), s.text(2), s.text(3), s.optional_text(4)};
}

class SqliteTokenRepository final : public TokenRepository {
 public:
  explicit SqliteTokenRepository(Store& store) : store_(store) {}

  TokenRecord create(const std::string& name, const std::string& role,
                     const std::string& hash) override {
    return store_.write([&](Database& db) {
      TokenRecord t{0, name, role, now_iso8601(), std::nullopt};
      db.prepare("INSERT INTO tokens(name, role, hash, created_at) VALUES (?, ?, ?, ?)")
          ->bind(1, name)
          .bind(2, role)
          .bind(3, hash)
          .bind(4, t.created_at)
          .run();
      t.id = db.last_insert_rowid();
      return t;
    });
  }

  Paged<TokenRecord> list(std::int64_t limit, std::int64_t offset) override {
    return store_.read([&](Database& db) {
      Paged<TokenRecord> page;
      auto s = db.prepare(sql_select(kTokenColumns, " FROM tokens ORDER BY id LIMIT ? OFFSET ?"));
      s->bind(1, limit).bind(2, offset);
      while (s->step()) page.items.push_back(token_row(*s));
      auto c = db.prepare("SELECT COUNT(*) FROM tokens");
      c->step();
      page.total = c->int64(0);
      return page;
    });
  }

  std::optional<TokenRecord> get(std::int64_t id) override {
    return store_.read([&](Database& db) -> std::optional<TokenRecord> {
      auto s = db.prepare(sql_select(kTokenColumns, " FROM tokens WHERE id = ?"));
      s->bind(1, id);
      if (!s->step()) return std::nullopt;
      return token_row(*s);
    });
  }

  Revoke revoke(std::int64_t id) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      auto s = db.prepare("SELECT revoked_at FROM tokens WHERE id = ?");
      s->bind(1, id);
      if (!s->step()) return Revoke::not_found;
      if (!s->is_null(0)) return Revoke::already_revoked;
      db.prepare("UPDATE tokens SET revoked_at = ? WHERE id = ?")
          ->bind(1, now_iso8601())
          .bind(2, id)
          .run();
      tx.commit();
      return Revoke::revoked;
    });
  }

  std::optional<TokenRecord> active_by_hash(const std::string& hash) override {
    return store_.read([&](Database& db) -> std::optional<TokenRecord> {
      auto s = db.prepare(
          sql_select(kTokenColumns, " FROM tokens WHERE hash = ? AND revoked_at IS NULL"));
      s->bind(1, hash);
      if (!s->step()) return std::nullopt;
      return token_row(*s);
    });
  }

 private:
  Store& store_;
};

}  // namespace

std::unique_ptr<TokenRepository> make_sqlite_token_repository(Store& store) {
  return std::make_unique<SqliteTokenRepository>(store);
}

}  // namespace vvt::server
