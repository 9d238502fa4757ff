#include "store.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "migrations.hpp"

namespace vvt::server {

thread_local Store* Store::holding_writer_ = nullptr;

Store::Store(const std::string& path, int readers) : path_(path), writer_(path) {
  version_ = apply_migrations(writer_, embedded_migrations());
  // Opened after the migrations, so that no reader ever sees an older schema.
  for (int i = 0; i < std::max(readers, 1); ++i) {
    readers_.push_back(std::make_unique<Database>(path, Database::Access::read_only));
    idle_.push_back(readers_.back().get());
  }
}

Store::Lease::Lease(Store& s) : store(s) {
  std::unique_lock lock(store.pool_mutex_);
  store.pool_free_.wait(lock, [&] { return !store.idle_.empty(); });
  db = store.idle_.back();
  store.idle_.pop_back();
}

Store::Lease::~Lease() {
  {
    std::lock_guard lock(store.pool_mutex_);
    store.idle_.push_back(db);
  }
  store.pool_free_.notify_one();
}

std::int64_t Store::size_bytes() {
  std::int64_t total = 0;
  for (const auto& file : {path_, path_ + "-wal"}) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (!ec) total += static_cast<std::int64_t>(size);
  }
  return total;
}

bool Store::healthy() {
  return read([](Database& db) {
    auto s = db.prepare("SELECT 1 FROM schema_migrations LIMIT 1");
    return s->step();
  });
}

}  // namespace vvt::server
