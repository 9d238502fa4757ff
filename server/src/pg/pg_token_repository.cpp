#include "pg/pg_token_repository.hpp"

#include "clock.hpp"

namespace vvt::server::pg {

namespace {

constexpr const char* kPgTokenColumns = "id, name, role, created_at, revoked_at";

TokenRecord pg_token_row(const PgResult& r, int i) {
  return {r.int64(i, 0), r.text(i, 1), r.text(i, 2), r.text(i, 3), r.optional_text(i, 4)};
}

class PgTokenRepository final : public TokenRepository {
 public:
  explicit PgTokenRepository(PgPool& pool) : pool_(pool) {}

  TokenRecord create(const std::string& name, const std::string& role,
                     const std::string& hash) override {
    return pool_.transaction([&](PgConnection& c) {
      auto r = c.query_with(std::string("INSERT INTO tokens(name, role, hash, created_at) VALUES "
                                        "($1, $2, $3, $4) RETURNING ") +
                                kPgTokenColumns,
                            name, role, hash, now_iso8601());
      return pg_token_row(r, 0);
    });
  }

  Paged<TokenRecord> list(std::int64_t limit, std::int64_t offset) override {
    return pool_.transaction([&](PgConnection& c) {
      Paged<TokenRecord> page;
      auto r = c.query_with(
          std::string("SELECT ") + kPgTokenColumns + " FROM tokens ORDER BY id LIMIT $1 OFFSET $2",
          limit, offset);
      for (int i = 0; i < r.rows(); ++i) page.items.push_back(pg_token_row(r, i));
      page.total = c.query("SELECT count(*) FROM tokens").int64(0, 0);
      return page;
    });
  }

  std::optional<TokenRecord> get(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<TokenRecord> {
      auto r =
          c.query_with(std::string("SELECT ") + kPgTokenColumns + " FROM tokens WHERE id = $1", id);
      if (r.rows() == 0) return std::nullopt;
      return pg_token_row(r, 0);
    });
  }

  Revoke revoke(std::int64_t id) override {
    return pool_.transaction([&](PgConnection& c) {
      // The row lock orders two revocations at once: one revokes, the other finds it revoked.
      auto r = c.query_with("SELECT revoked_at FROM tokens WHERE id = $1 FOR UPDATE", id);
      if (r.rows() == 0) return Revoke::not_found;
      if (!r.is_null(0, 0)) return Revoke::already_revoked;
      c.query_with("UPDATE tokens SET revoked_at = $1 WHERE id = $2", now_iso8601(), id);
      return Revoke::revoked;
    });
  }

  std::optional<TokenRecord> active_by_hash(const std::string& hash) override {
    return pool_.transaction([&](PgConnection& c) -> std::optional<TokenRecord> {
      auto r = c.query_with(std::string("SELECT ") + kPgTokenColumns +
                                " FROM tokens WHERE hash = $1 AND revoked_at IS NULL",
                            hash);
      if (r.rows() == 0) return std::nullopt;
      return pg_token_row(r, 0);
    });
  }

 private:
  PgPool& pool_;
};

}  // namespace

std::unique_ptr<TokenRepository> make_pg_token_repository(PgPool& pool) {
  return std::make_unique<PgTokenRepository>(pool);
}

}  // namespace vvt::server::pg
