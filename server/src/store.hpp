#pragma once
// The server's SQLite store: one write connection, serialised, and a small pool of read
// connections. In WAL mode a reader sees the last committed state and never waits for the writer,
// so a long import (one write transaction) does not hold up /health or the GETs. Every change, and
// every read whose answer decides a following write, runs on the writer in one transaction.
// Neither runs on an I/O thread (io_thread.hpp): that is a logic_error.
//
// write() nests: on the thread that holds the writer, write() and read() run on the writer
// connection, so they see its uncommitted changes, and a nested Transaction is a savepoint. That
// lets one caller make several repositories' changes one transaction (the idempotent POSTs).

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "database.hpp"
#include "io_thread.hpp"

namespace vvt::server {

class Store {
 public:
  static constexpr int kDefaultReaders = 4;

  // Opens the file and applies the embedded migrations; MigrationError on a newer database.
  explicit Store(const std::string& path, int readers = kDefaultReaders);

  // Runs fn(Database&) on the write connection and returns its result.
  template <class F>
  auto write(F&& fn) {
    refuse_io_thread();
    std::lock_guard lock(writer_mutex_);
    const Holder holder(*this);
    return fn(writer_);
  }

  // Runs fn(Database&) on a read connection (query_only: a statement that writes fails) and returns
  // its result. Waits only while every read connection is busy.
  template <class F>
  auto read(F&& fn) {
    refuse_io_thread();
    if (holding_writer_ == this) return fn(writer_);  // inside write(): read what it wrote
    Lease lease(*this);
    return fn(*lease.db);
  }

  int schema_version() const { return version_; }
  const std::string& path() const { return path_; }
  // Main file plus write-ahead log, in bytes.
  std::int64_t size_bytes();
  // A read connection answers a query on the schema table (what /health reports as "database").
  bool healthy();

 private:
  struct Lease {
    explicit Lease(Store& s);
    ~Lease();
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Store& store;
    Database* db;
  };
  // Marks the writer as held by this thread for the scope (nested holders restore the outer).
  struct Holder {
    explicit Holder(Store& s) : previous(holding_writer_) { holding_writer_ = &s; }
    ~Holder() { holding_writer_ = previous; }
    Holder(const Holder&) = delete;
    Holder& operator=(const Holder&) = delete;
    Store* previous;
  };
  static thread_local Store* holding_writer_;

  static void refuse_io_thread() {
    if (on_io_thread()) throw std::logic_error("SQL on an I/O thread");
  }

  std::string path_;
  std::recursive_mutex writer_mutex_;
  Database writer_;
  int version_ = 0;
  std::vector<std::unique_ptr<Database>> readers_;
  std::mutex pool_mutex_;
  std::condition_variable pool_free_;
  std::vector<Database*> idle_;
};

}  // namespace vvt::server
