#pragma once
// The storage the server runs on, chosen at start from --db: its repositories, and what its
// exceptions mean for an answer. The Application owns one and sees only these; the SQLite backend
// is here, the PostgreSQL one in src/pg/ (pg_storage.hpp), which main.cpp links in.

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "config.hpp"
#include "repositories.hpp"
#include "store.hpp"

namespace vvt::server {

// How a storage error is answered.
enum class StorageFailure {
  busy,         // a lock or a conflicting transaction: 503 with Retry-After, nothing written
  unavailable,  // the database cannot be reached: 503 with Retry-After
  conflict,     // a constraint refused the change: 409
  error,        // anything else from the database: 500, logged
};

class StorageBackend {
 public:
  virtual ~StorageBackend() = default;
  virtual Repositories& repos() = 0;
  // nullopt when e is not this backend's error.
  virtual std::optional<StorageFailure> classify(const std::exception& e) const = 0;
  // Where the data is, for the start line and log: a path, or a URL without its password.
  virtual std::string where() const = 0;
  // The SQLite store, for tests that look at the file itself; nullptr on other backends.
  virtual Store* sqlite_store() { return nullptr; }
};

// Opens (and migrates) the storage the configuration names; MigrationError on a newer schema.
using StorageOpener = std::function<std::unique_ptr<StorageBackend>(const ServerConfig&)>;

// The SQLite file at config.db.
std::unique_ptr<StorageBackend> open_sqlite_storage(const ServerConfig& config);

}  // namespace vvt::server
