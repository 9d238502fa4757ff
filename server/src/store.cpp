#include "store.hpp"

#include <filesystem>
#include <system_error>

#include "migrations.hpp"

namespace vvt::server {

Store::Store(const std::string& path) : path_(path), db_(path) {
  version_ = apply_migrations(db_, embedded_migrations());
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
  return with_db([](Database& db) {
    auto s = db.prepare("SELECT 1 FROM schema_migrations LIMIT 1");
    return s->step();
  });
}

}  // namespace vvt::server
