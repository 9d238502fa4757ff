#pragma once
// Row helpers the SQLite repositories share. `table` is always a name from the code, never from
// input.

#include <cstdint>
#include <string>
#include <string_view>

#include "database.hpp"
#include "store.hpp"

namespace vvt::server {

inline bool row_exists(Database& db, std::string_view table, std::int64_t id) {
  auto s = db.prepare("SELECT 1 FROM " + std::string(table) + " WHERE id = ?");
  s->bind(1, id);
  return s->step();
}

inline bool row_exists(Store& store, std::string_view table, std::int64_t id) {
  return store.read([&](Database& db) { return row_exists(db, table, id); });
}

// Deletes the row in one transaction. Remove is a repository's enum with removed, not_found and
// in_use; in_use when a foreign key (ON DELETE RESTRICT) refuses the delete.
template <class Remove>
Remove remove_restricted(Store& store, std::string_view table, std::int64_t id) {
  return store.write([&](Database& db) {
    Transaction tx(db);
    if (!row_exists(db, table, id)) return Remove::not_found;
    try {
      db.prepare("DELETE FROM " + std::string(table) + " WHERE id = ?")->bind(1, id).run();
    } catch (const DbError& e) {
      if (!e.is_foreign_key_violation()) throw;
      return Remove::in_use;
    }
    tx.commit();
    return Remove::removed;
  });
}

}  // namespace vvt::server
