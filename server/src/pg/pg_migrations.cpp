#include "pg/pg_migrations.hpp"

#include "clock.hpp"

namespace vvt::server::pg {

namespace {

// Holds the session-level advisory lock for its scope (released also if the session dies).
class MigrationLock {
 public:
  explicit MigrationLock(PgConnection& c) : c_(c) {
    c_.query_with("SELECT pg_advisory_lock($1)", static_cast<std::int64_t>(kMigrationLockKey));
  }
  ~MigrationLock() {
    try {
      if (c_.ok()) {
        c_.query_with("SELECT pg_advisory_unlock($1)",
                      static_cast<std::int64_t>(kMigrationLockKey));
      }
    } catch (...) {  // a destructor: closing the session releases it anyway
    }
  }
  MigrationLock(const MigrationLock&) = delete;
  MigrationLock& operator=(const MigrationLock&) = delete;

 private:
  PgConnection& c_;
};

}  // namespace

int pg_schema_version(PgConnection& c) {
  auto exists = c.query("SELECT to_regclass('schema_migrations') IS NOT NULL");
  if (!exists.boolean(0, 0)) return 0;
  return static_cast<int>(
      c.query("SELECT COALESCE(MAX(version), 0) FROM schema_migrations").int64(0, 0));
}

int apply_pg_migrations(PgConnection& c, std::span<const Migration> migrations) {
  for (size_t i = 1; i < migrations.size(); ++i) {
    if (migrations[i].version <= migrations[i - 1].version) {
      throw MigrationError("migrations out of order at " + std::string(migrations[i].name));
    }
  }
  // Before anything else, even CREATE TABLE IF NOT EXISTS: two sessions creating the same table
  // at once can both pass the IF NOT EXISTS and one fails on the catalog's unique index.
  const MigrationLock lock(c);
  c.exec(
      "CREATE TABLE IF NOT EXISTS schema_migrations (version integer PRIMARY KEY, name text NOT "
      "NULL, applied_at text NOT NULL)");
  const int current = pg_schema_version(c);
  const int newest = migrations.empty() ? 0 : migrations.back().version;
  if (current > newest) {
    throw MigrationError("database schema version " + std::to_string(current) +
                         " is newer than this server knows (" + std::to_string(newest) +
                         "); refusing to start");
  }
  for (const auto& m : migrations) {
    if (m.version <= current) continue;
    try {
      PgTransaction tx(c);
      c.exec(std::string(m.sql));
      c.query_with("INSERT INTO schema_migrations(version, name, applied_at) VALUES ($1, $2, $3)",
                   m.version, m.name, now_iso8601());
      tx.commit();
    } catch (const PgError& e) {
      throw MigrationError("migration " + std::string(m.name) + " failed: " + e.what());
    }
  }
  return pg_schema_version(c);
}

}  // namespace vvt::server::pg
