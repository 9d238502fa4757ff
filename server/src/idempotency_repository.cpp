#include "idempotency_repository.hpp"

#include <cstdlib>

#include <nlohmann/json.hpp>

#include "database.hpp"

namespace vvt::server {

using nlohmann::json;

std::string stored_response_text(const Response& response) {
  json headers = json::array();
  for (const auto& [name, value] : response.headers) headers.push_back({name, value});
  return json{
      {"content_type", response.content_type}, {"headers", headers}, {"body", response.body}}
      .dump();
}

Response response_from_stored(int status, const std::string& text) {
  const json j = json::parse(text);
  Response r;
  r.status = status;
  r.content_type = j.at("content_type").get<std::string>();
  for (const auto& h : j.at("headers")) r.headers.emplace_back(h.at(0), h.at(1));
  r.body = j.at("body").get<std::string>();
  return r;
}

namespace {

class SqliteIdempotencyRepository final : public IdempotencyRepository {
 public:
  SqliteIdempotencyRepository(Store& store, bool crash_before_commit)
      : store_(store), crash_before_commit_(crash_before_commit) {}

  ClaimResult claim(const std::string& scope, const std::string& key,
                    const std::string& fingerprint, std::int64_t now_s, std::int64_t expiry_s,
                    std::int64_t stale_s) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      db.prepare("DELETE FROM idempotency_keys WHERE created_at < ?")
          ->bind(1, now_s - expiry_s)
          .run();
      db.prepare(
            "DELETE FROM idempotency_keys WHERE scope = ? AND key = ? AND status IS NULL AND "
            "created_at < ?")
          ->bind(1, scope)
          .bind(2, key)
          .bind(3, now_s - stale_s)
          .run();
      auto s = db.prepare(
          "SELECT fingerprint, status, response FROM idempotency_keys WHERE scope = ? AND key = ?");
      s->bind(1, scope).bind(2, key);
      ClaimResult out;
      if (s->step()) {
        if (s->text(0) != fingerprint) {
          out.claim = Claim::mismatch;
        } else if (s->is_null(1)) {
          out.claim = Claim::in_flight;
        } else {
          out.claim = Claim::replay;
          out.response = response_from_stored(static_cast<int>(s->int64(1)), s->text(2));
        }
      } else {
        db.prepare(
              "INSERT INTO idempotency_keys(scope, key, fingerprint, created_at) VALUES (?, ?, ?, "
              "?)")
            ->bind(1, scope)
            .bind(2, key)
            .bind(3, fingerprint)
            .bind(4, now_s)
            .run();
        out.claim = Claim::claimed;
      }
      tx.commit();
      return out;
    });
  }

  void complete(const std::string& scope, const std::string& key,
                const Response& response) override {
    const std::string stored = stored_response_text(response);
    store_.write([&](Database& db) {
      db.prepare("UPDATE idempotency_keys SET status = ?, response = ? WHERE scope = ? AND key = ?")
          ->bind(1, static_cast<std::int64_t>(response.status))
          .bind(2, stored)
          .bind(3, scope)
          .bind(4, key)
          .run();
    });
  }

  Response atomically(const std::function<Response(bool& commit)>& fn) override {
    return store_.write([&](Database& db) {
      Transaction tx(db);
      bool commit = false;
      Response r = fn(commit);
      if (commit) {
        if (crash_before_commit_) std::_Exit(70);  // test hook: the crash this guards against
        tx.commit();
      }
      return r;
    });
  }

 private:
  Store& store_;
  bool crash_before_commit_;
};

}  // namespace

std::unique_ptr<IdempotencyRepository> make_sqlite_idempotency_repository(
    Store& store, bool crash_before_commit) {
  return std::make_unique<SqliteIdempotencyRepository>(store, crash_before_commit);
}

}  // namespace vvt::server
