#pragma once
// The PostgreSQL backend's connections: a small pool on one URL. Every repository call runs in a
// transaction of its own on a leased connection, except inside another pool transaction on the
// same thread, where it runs on that transaction's connection and becomes part of it (as nested
// Store::write calls do on SQLite): that is how UnitOfWork and JobRepository::finish's commit
// make several repositories' calls one transaction. A connection the server dropped is replaced
// on its next lease.

#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <type_traits>
#include <vector>

#include "pg/pg_connection.hpp"

namespace vvt::server::pg {

class PgPool {
 public:
  static constexpr int kDefaultSize = 4;
  // Connects once at once, so that a wrong URL or an unreachable server fails here (PgError).
  explicit PgPool(std::string url, int size = kDefaultSize);
  ~PgPool();
  PgPool(const PgPool&) = delete;
  PgPool& operator=(const PgPool&) = delete;

  // Runs fn(PgConnection&) between BEGIN and COMMIT (rolled back if it throws) and returns its
  // result; nested on this thread, it joins the outer transaction.
  template <class F>
  auto transaction(F&& fn) {
    if (held_pool_ == this) return fn(*held_);
    Lease lease(*this);
    const Holder holder(*this, *lease.conn);
    PgTransaction tx(*lease.conn);
    if constexpr (std::is_void_v<decltype(fn(*lease.conn))>) {
      fn(*lease.conn);
      tx.commit();
    } else {
      auto out = fn(*lease.conn);
      tx.commit();
      return out;
    }
  }

  const std::string& url() const { return url_; }

 private:
  struct Lease {
    explicit Lease(PgPool& p);
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    PgPool& pool;
    PgConnection* conn;
  };
  struct Holder {
    Holder(PgPool& p, PgConnection& c) : previous_pool(held_pool_), previous(held_) {
      held_pool_ = &p;
      held_ = &c;
    }
    ~Holder() {
      held_pool_ = previous_pool;
      held_ = previous;
    }
    Holder(const Holder&) = delete;
    Holder& operator=(const Holder&) = delete;
    PgPool* previous_pool;
    PgConnection* previous;
  };
  static thread_local PgPool* held_pool_;
  static thread_local PgConnection* held_;

  std::string url_;
  int size_;
  std::mutex mutex_;
  std::condition_variable free_;
  std::vector<std::unique_ptr<PgConnection>> all_;
  std::vector<PgConnection*> idle_;
};

}  // namespace vvt::server::pg
