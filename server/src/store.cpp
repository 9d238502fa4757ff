#include "store.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include "migrations.hpp"

namespace vvt::server {

thread_local Store* Store::holding_writer_ = nullptr;

Store::Store(const std::string& path, int readers, WalPolicy wal)
    : path_(path), wal_(wal), writer_(path) {
  writer_.exec("PRAGMA journal_size_limit=" + std::to_string(wal_.size_limit_bytes));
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

void Store::checkpoint_if_due() noexcept {
  const int frames = writer_.wal_frames();
  if (frames < wal_.checkpoint_frames) return;
  const auto now = std::chrono::steady_clock::now();
  const bool restart = frames >= wal_.restart_frames && now >= next_restart_;
  bool complete = false;
  try {
    complete =
        restart
            ? writer_.checkpoint(Database::CheckpointMode::restart, wal_.restart_wait).complete()
            : writer_.checkpoint(Database::CheckpointMode::passive).complete();
  } catch (const DbError&) {
    // The write itself has committed; the next write tries again.
  }
  if (restart && !complete) next_restart_ = now + wal_.restart_retry;
  std::lock_guard lock(counters_mutex_);
  ++(restart ? counters_.restart_checkpoints : counters_.checkpoints);
  if (!complete) ++counters_.incomplete_checkpoints;
}

StorageFigures Store::figures() {
  StorageFigures f;
  {
    std::lock_guard lock(counters_mutex_);
    f = counters_;
  }
  std::error_code ec;
  const auto main_file = std::filesystem::file_size(path_, ec);
  if (!ec) f.database_bytes = static_cast<std::int64_t>(main_file);
  const auto log_file = std::filesystem::file_size(path_ + "-wal", ec);
  if (!ec) f.log_bytes = static_cast<std::int64_t>(log_file);
  f.database_bytes += f.log_bytes;
  return f;
}

bool Store::healthy() {
  return read([](Database& db) {
    auto s = db.prepare("SELECT 1 FROM schema_migrations LIMIT 1");
    return s->step();
  });
}

}  // namespace vvt::server
