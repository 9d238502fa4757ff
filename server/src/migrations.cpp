#include "migrations.hpp"

#include "clock.hpp"

namespace vvt::server {

int schema_version(Database& db) {
  auto s = db.prepare("SELECT COALESCE(MAX(version), 0) FROM schema_migrations");
  return s->step() ? static_cast<int>(s->int64(0)) : 0;
}

int apply_migrations(Database& db, std::span<const Migration> migrations) {
  for (size_t i = 1; i < migrations.size(); ++i) {
    if (migrations[i].version <= migrations[i - 1].version) {
      throw MigrationError("migrations out of order at " + std::string(migrations[i].name));
    }
  }
  db.exec(
      "CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, name TEXT NOT "
      "NULL, applied_at TEXT NOT NULL)");
  const int current = schema_version(db);
  const int newest = migrations.empty() ? 0 : migrations.back().version;
  if (current > newest) {
    throw MigrationError("database schema version " + std::to_string(current) +
                         " is newer than this server knows (" + std::to_string(newest) +
                         "); refusing to start");
  }
  // Foreign keys off while migrating (SQLite's procedure for rebuilding a table: a DROP TABLE
  // with them on would cascade into the tables that reference it), checked before each commit.
  db.exec("PRAGMA foreign_keys = OFF");
  struct ForeignKeysBackOn {
    Database& db;
    ~ForeignKeysBackOn() { db.exec("PRAGMA foreign_keys = ON"); }
  } back_on{db};
  for (const auto& m : migrations) {
    if (m.version <= current) continue;
    Transaction tx(db);
    db.exec(std::string(m.sql));
    if (db.prepare("PRAGMA foreign_key_check")->step()) {
      throw MigrationError("migration " + std::string(m.name) + " leaves a foreign key violated");
    }
    db.prepare("INSERT INTO schema_migrations(version, name, applied_at) VALUES (?, ?, ?)")
        ->bind(1, m.version)
        .bind(2, m.name)
        .bind(3, now_iso8601())
        .run();
    tx.commit();
  }
  return schema_version(db);
}

}  // namespace vvt::server
