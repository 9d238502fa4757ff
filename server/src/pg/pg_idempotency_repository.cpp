#include "pg/pg_idempotency_repository.hpp"

#include <cstdlib>

#include <nlohmann/json.hpp>

namespace vvt::server::pg {

namespace {

class PgIdempotencyRepository final : public IdempotencyRepository {
 public:
  PgIdempotencyRepository(PgPool& pool, bool crash_before_commit)
      : pool_(pool), crash_before_commit_(crash_before_commit) {}

  ClaimResult claim(const std::string& scope, const std::string& key,
                    const std::string& fingerprint, std::int64_t now_s, std::int64_t expiry_s,
                    std::int64_t stale_s) override {
    return pool_.transaction([&](PgConnection& c) {
      c.query_with("DELETE FROM idempotency_keys WHERE created_at < $1", now_s - expiry_s);
      c.query_with(
          "DELETE FROM idempotency_keys WHERE scope = $1 AND key = $2 AND status IS NULL AND "
          "created_at < $3",
          scope, key, now_s - stale_s);
      ClaimResult out;
      // Of two requests with one key at once (on any replica), one inserts; the other's insert
      // waits for that transaction and then does nothing, and it reads the row below.
      if (c.query_with("INSERT INTO idempotency_keys(scope, key, fingerprint, created_at) VALUES "
                       "($1, $2, $3, $4) ON CONFLICT (scope, key) DO NOTHING",
                       scope, key, fingerprint, now_s)
              .affected() == 1) {
        out.claim = Claim::claimed;
        return out;
      }
      auto r = c.query_with(
          "SELECT fingerprint, status, response FROM idempotency_keys WHERE scope = $1 AND key = "
          "$2",
          scope, key);
      if (r.rows() == 0) {
        // The claim that blocked the insert was rolled back meanwhile: nothing holds the key.
        c.query_with(
            "INSERT INTO idempotency_keys(scope, key, fingerprint, created_at) VALUES ($1, $2, "
            "$3, $4)",
            scope, key, fingerprint, now_s);
        out.claim = Claim::claimed;
      } else if (r.text(0, 0) != fingerprint) {
        out.claim = Claim::mismatch;
      } else if (r.is_null(0, 1)) {
        out.claim = Claim::in_flight;
      } else {
        out.claim = Claim::replay;
        out.response = response_from_stored(static_cast<int>(r.int64(0, 1)), r.text(0, 2));
      }
      return out;
    });
  }

  void complete(const std::string& scope, const std::string& key,
                const Response& response) override {
    const std::string stored = stored_response_text(response);
    pool_.transaction([&](PgConnection& c) {
      c.query_with(
          "UPDATE idempotency_keys SET status = $1, response = $2 WHERE scope = $3 AND key = $4",
          response.status, stored, scope, key);
    });
  }

  Response atomically(const std::function<Response(bool& commit)>& fn) override {
    return pool_.transaction([&](PgConnection& c) {
      // A savepoint, so that an answer without commit rolls back what fn wrote (also when this
      // joins an outer transaction, as a nested SQLite transaction does) and no error is needed
      // to end the pool's transaction.
      c.exec("SAVEPOINT vvt_atomically");
      bool commit = false;
      Response r = fn(commit);
      if (!commit) {
        c.exec("ROLLBACK TO SAVEPOINT vvt_atomically");
        return r;
      }
      if (crash_before_commit_) std::_Exit(70);  // test hook: the crash this guards against
      c.exec("RELEASE SAVEPOINT vvt_atomically");
      return r;
    });
  }

 private:
  PgPool& pool_;
  bool crash_before_commit_;
};

}  // namespace

std::unique_ptr<IdempotencyRepository> make_pg_idempotency_repository(PgPool& pool,
                                                                      bool crash_before_commit) {
  return std::make_unique<PgIdempotencyRepository>(pool, crash_before_commit);
}

}  // namespace vvt::server::pg
