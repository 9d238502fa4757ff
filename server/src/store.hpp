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
//
// The Store checkpoints the write-ahead log itself, at the end of an outermost write() (when none
// of its statements is stepping, which SQLite's own auto-checkpoint needs and silently lacked).
// Readers that always hold a snapshot keep a passive checkpoint from letting the log restart, so
// beyond a bound the checkpoint waits for them (restart); the file is then cut back to a limit.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "database.hpp"
#include "io_thread.hpp"
#include "storage_figures.hpp"

namespace vvt::server {

struct WalPolicy {
  int checkpoint_frames = 1000;  // passive checkpoint from this WAL size (SQLite's default)
  int restart_frames = 16384;    // restart checkpoint (waits for readers) from this size
  // How long a restart may hold up the writer waiting for readers, and the pause after one that
  // failed: readers that always overlap on one snapshot can starve it.
  std::chrono::milliseconds restart_wait{200};
  std::chrono::milliseconds restart_retry{1000};
  std::int64_t size_limit_bytes = std::int64_t{64} << 20;  // the WAL file is cut back to this
};

class Store {
 public:
  static constexpr int kDefaultReaders = 4;

  // Opens the file and applies the embedded migrations; MigrationError on a newer database.
  explicit Store(const std::string& path, int readers = kDefaultReaders, WalPolicy wal = {});

  // Runs fn(Database&) on the write connection and returns its result.
  template <class F>
  auto write(F&& fn) {
    refuse_io_thread();
    std::lock_guard lock(writer_mutex_);
    const CheckpointAfter checkpoint(*this, holding_writer_ != this);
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
  // A read connection answers a query on the schema table (what /health reports as "database").
  bool healthy();
  // Sizes and the checkpoints so far.
  StorageFigures figures();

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
  // Destroyed after the write's statements (and after Holder): checkpoints an outermost write.
  struct CheckpointAfter {
    CheckpointAfter(Store& s, bool outermost) : store(s), active(outermost) {}
    ~CheckpointAfter() {
      if (active) store.checkpoint_if_due();
    }
    CheckpointAfter(const CheckpointAfter&) = delete;
    CheckpointAfter& operator=(const CheckpointAfter&) = delete;
    Store& store;
    bool active;
  };
  void checkpoint_if_due() noexcept;

  static void refuse_io_thread() {
    if (on_io_thread()) throw std::logic_error("SQL on an I/O thread");
  }

  std::string path_;
  WalPolicy wal_;
  std::mutex counters_mutex_;
  StorageFigures counters_;                               // the checkpoint counts
  std::chrono::steady_clock::time_point next_restart_{};  // writer only
  std::recursive_mutex writer_mutex_;
  Database writer_;
  int version_ = 0;
  std::vector<std::unique_ptr<Database>> readers_;
  std::mutex pool_mutex_;
  std::condition_variable pool_free_;
  std::vector<Database*> idle_;
};

}  // namespace vvt::server
