#include "pg/pg_storage.hpp"

#include <algorithm>

#include "pg/pg_migrations.hpp"
#include "pg/pg_repositories.hpp"

namespace vvt::server::pg {

namespace {

// Connections: the job workers, the request and compute pools and the agents' storage thread
// each hold at most one at a time (nested calls join the thread's transaction); beyond the size
// a call waits for one to come back.
constexpr int kServerPoolSize = 8;

int pg_migrate_at_start(const std::string& url) {
  PgConnection c(url);
  return apply_pg_migrations(c, embedded_postgresql_migrations());
}

class PgStorage final : public StorageBackend {
 public:
  explicit PgStorage(const ServerConfig& config)
      : schema_version_(pg_migrate_at_start(config.db)),
        pool_(config.db, std::max(kServerPoolSize, config.workers + 4)),
        repositories_(pool_, schema_version_, config.test_crash_before_idempotent_commit),
        where_(redact_url(config.db)) {}

  Repositories& repos() override { return repositories_.get(); }

  std::optional<StorageFailure> classify(const std::exception& e) const override {
    const auto* pg = dynamic_cast<const PgError*>(&e);
    if (pg == nullptr) return std::nullopt;
    if (pg->is_constraint()) return StorageFailure::conflict;
    // Serialization failure, deadlock, lock timeout: nothing was written, a retry may pass.
    if (pg->is_retryable() || pg->sqlstate() == "55P03") return StorageFailure::busy;
    // Connection exceptions, and the server shutting down or restarting.
    if (pg->sqlstate().starts_with("08") || pg->sqlstate().starts_with("57P")) {
      return StorageFailure::unavailable;
    }
    return StorageFailure::error;
  }

  std::string where() const override { return where_; }

 private:
  int schema_version_;
  PgPool pool_;
  PgRepositories repositories_;
  std::string where_;
};

}  // namespace

std::string redact_url(const std::string& url) {
  const auto scheme = url.find("://");
  if (scheme == std::string::npos) return url;
  const auto start = scheme + 3;
  const auto at = url.find('@', start);
  if (at == std::string::npos || url.find('/', start) < at) return url;
  const auto colon = url.find(':', start);
  if (colon == std::string::npos || colon > at) return url;
  return url.substr(0, colon + 1) + "***" + url.substr(at);
}

std::unique_ptr<StorageBackend> open_pg_storage(const ServerConfig& config) {
  return std::make_unique<PgStorage>(config);
}

std::unique_ptr<StorageBackend> open_storage(const ServerConfig& config) {
  if (is_postgresql_url(config.db)) return open_pg_storage(config);
  return open_sqlite_storage(config);
}

}  // namespace vvt::server::pg
