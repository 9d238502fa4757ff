#pragma once
// The PostgreSQL IdempotencyRepository: the same behaviour as the SQLite one
// (idempotency_repository.hpp). A key is claimed by INSERT ... ON CONFLICT on the table's primary
// key, so it holds across replicas sharing the database, not only within one process.

#include <memory>

#include "idempotency_repository.hpp"
#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

// crash_before_commit: the test hook, as make_sqlite_idempotency_repository's.
std::unique_ptr<IdempotencyRepository> make_pg_idempotency_repository(
    PgPool& pool, bool crash_before_commit = false);

}  // namespace vvt::server::pg
