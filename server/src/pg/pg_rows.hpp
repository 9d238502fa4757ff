#pragma once
// Row helpers the PostgreSQL repositories share (the twin of sqlite_rows.hpp). `table` is always
// a name from the code, never from input.

#include <cstdint>
#include <string>
#include <string_view>

#include "pg/pg_pool.hpp"

namespace vvt::server::pg {

// Whether the row exists; for_update also locks it until the transaction ends, so that a
// concurrent delete or reference waits.
inline bool pg_row_exists(PgConnection& c, std::string_view table, std::int64_t id,
                          bool for_update = false) {
  return c.query_with("SELECT 1 FROM " + std::string(table) + " WHERE id = $1" +
                          (for_update ? " FOR UPDATE" : ""),
                      id)
             .rows() > 0;
}

inline bool pg_row_exists(PgPool& pool, std::string_view table, std::int64_t id) {
  return pool.transaction([&](PgConnection& c) { return pg_row_exists(c, table, id); });
}

// Deletes the row in one transaction. Remove is a repository's enum with removed, not_found and
// in_use; in_use when a foreign key (ON DELETE RESTRICT) refuses the delete. The DELETE runs in
// a savepoint: a failed statement aborts a PostgreSQL transaction, and the caller's transaction
// (a unit of work around this call) must stay usable after the refusal.
template <class Remove>
Remove pg_remove_restricted(PgPool& pool, std::string_view table, std::int64_t id) {
  return pool.transaction([&](PgConnection& c) {
    if (!pg_row_exists(c, table, id, true)) return Remove::not_found;
    c.exec("SAVEPOINT vvt_remove");
    try {
      c.query_with("DELETE FROM " + std::string(table) + " WHERE id = $1", id);
    } catch (const PgError& e) {
      if (!e.is_foreign_key_violation()) throw;
      c.exec("ROLLBACK TO SAVEPOINT vvt_remove");
      return Remove::in_use;
    }
    c.exec("RELEASE SAVEPOINT vvt_remove");
    return Remove::removed;
  });
}

}  // namespace vvt::server::pg
