#include "pg/pg_pool.hpp"

#include <algorithm>
#include <stdexcept>

namespace vvt::server::pg {

thread_local PgPool* PgPool::held_pool_ = nullptr;
thread_local PgConnection* PgPool::held_ = nullptr;

PgPool::PgPool(std::string url, int size) : url_(std::move(url)), size_(size) {
  if (size_ < 1) throw std::invalid_argument("PgPool: size must be at least 1");
  all_.push_back(std::make_unique<PgConnection>(url_));
  idle_.push_back(all_.back().get());
}

PgPool::~PgPool() = default;

PgPool::Lease::Lease(PgPool& p) : pool(p), conn(nullptr) {
  std::unique_lock lock(pool.mutex_);
  // More connections on demand, up to the size; beyond it wait for one to come back.
  if (pool.idle_.empty() && static_cast<int>(pool.all_.size()) < pool.size_) {
    pool.all_.push_back(std::make_unique<PgConnection>(pool.url_));
    pool.idle_.push_back(pool.all_.back().get());
  }
  pool.free_.wait(lock, [&] { return !pool.idle_.empty(); });
  conn = pool.idle_.back();
  pool.idle_.pop_back();
  if (!conn->ok()) {
    // The server dropped it (a restart, a failover): a fresh one in its place.
    auto it = std::find_if(pool.all_.begin(), pool.all_.end(),
                           [&](const auto& c) { return c.get() == conn; });
    try {
      *it = std::make_unique<PgConnection>(pool.url_);
    } catch (...) {
      pool.idle_.push_back(conn);  // still broken; the next lease tries again
      pool.free_.notify_one();
      throw;
    }
    conn = it->get();
  }
}

PgPool::Lease::~Lease() {
  {
    std::lock_guard lock(pool.mutex_);
    pool.idle_.push_back(conn);
  }
  pool.free_.notify_one();
}

}  // namespace vvt::server::pg
