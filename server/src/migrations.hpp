#pragma once
// Schema migrations: migrations/NNNN_name.sql, embedded into the binary at build time, applied in
// order at start, each inside a transaction, and recorded in schema_migrations.

#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

#include "database.hpp"

namespace vvt::server {

struct Migration {
  int version;
  std::string_view name;
  std::string_view sql;
};

class MigrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The migrations compiled into this binary, in version order.
std::span<const Migration> embedded_migrations();

// Applies the missing migrations and returns the schema version. Throws MigrationError if the
// database comes from a newer version than the newest migration given (we never downgrade), or if
// the list is not strictly increasing.
int apply_migrations(Database& db, std::span<const Migration> migrations);

// The highest recorded version (0 for a fresh database).
int schema_version(Database& db);

}  // namespace vvt::server
