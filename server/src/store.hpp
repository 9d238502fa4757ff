#pragma once
// The server's SQLite store: one connection guarded by a mutex (SQLite calls are short; numerics
// never run under it), opened in WAL mode with foreign keys, migrated at construction.

#include <cstdint>
#include <mutex>
#include <string>

#include "database.hpp"

namespace vvt::server {

class Store {
 public:
  // Opens the file and applies the embedded migrations; MigrationError on a newer database.
  explicit Store(const std::string& path);

  // Runs fn(Database&) under the store's lock and returns its result.
  template <class F>
  auto with_db(F&& fn) {
    std::lock_guard lock(mutex_);
    return fn(db_);
  }

  int schema_version() const { return version_; }
  const std::string& path() const { return path_; }
  // Main file plus write-ahead log, in bytes.
  std::int64_t size_bytes();
  // PRAGMA quick_check == "ok".
  bool healthy();

 private:
  std::string path_;
  std::mutex mutex_;
  Database db_;
  int version_ = 0;
};

}  // namespace vvt::server
