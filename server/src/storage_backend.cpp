#include "storage_backend.hpp"

#include "database.hpp"

namespace vvt::server {

namespace {

std::optional<StorageFailure> classify_sqlite_error(const std::exception& e) {
  const auto* db = dynamic_cast<const DbError*>(&e);
  if (db == nullptr) return std::nullopt;
  // Busy: another process holds the database file's lock past the busy timeout.
  if (db->is_busy()) return StorageFailure::busy;
  if (db->is_constraint()) return StorageFailure::conflict;
  return StorageFailure::error;
}

class SqliteStorage final : public StorageBackend {
 public:
  explicit SqliteStorage(const ServerConfig& config)
      : store_(config.db), repositories_(store_, config.test_crash_before_idempotent_commit) {}
  Repositories& repos() override { return repositories_.get(); }
  std::optional<StorageFailure> classify(const std::exception& e) const override {
    return classify_sqlite_error(e);
  }
  std::string where() const override { return store_.path(); }
  Store* sqlite_store() override { return &store_; }

 private:
  Store store_;
  SqliteRepositories repositories_;
};

}  // namespace

std::unique_ptr<StorageBackend> open_sqlite_storage(const ServerConfig& config) {
  return std::make_unique<SqliteStorage>(config);
}

}  // namespace vvt::server
