#pragma once
// The PostgreSQL schema: migrations/postgresql/NNNN_name.sql, the same versions and names as the
// SQLite migrations in migrations/ (the build checks this), embedded at build time and applied at
// start. Replicas starting at once serialise on a session advisory lock, so each migration runs
// once; each runs in its own transaction (PostgreSQL's DDL is transactional, so a failing one
// leaves nothing behind). A database from a newer version is refused, as with SQLite.

#include <span>

#include "migrations.hpp"  // Migration, MigrationError
#include "pg/pg_connection.hpp"

namespace vvt::server::pg {

// The key of the advisory lock held while migrating (any 64-bit value that nothing else uses).
inline constexpr long long kMigrationLockKey = 0x7676746c61620001;  // "vvtlab" 1

// The PostgreSQL migrations compiled into this binary, in version order.
std::span<const Migration> embedded_postgresql_migrations();

// Applies the missing migrations under the advisory lock and returns the schema version.
// MigrationError on a newer database, an out-of-order list, or a failing migration (named).
int apply_pg_migrations(PgConnection& c, std::span<const Migration> migrations);

// The highest recorded version (0 for a fresh database).
int pg_schema_version(PgConnection& c);

}  // namespace vvt::server::pg
