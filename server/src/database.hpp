#pragma once
// A thin RAII layer over SQLite: one connection, prepared statements (cached by SQL text), and
// transactions that roll back unless committed. Errors become DbError with SQLite's extended code
// so that callers can map constraint violations (unique, foreign key) to HTTP 409.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>

struct sqlite3;
struct sqlite3_stmt;

namespace vvt::server {

class DbError : public std::runtime_error {
 public:
  DbError(const std::string& what, int code) : std::runtime_error(what), code_(code) {}
  int code() const { return code_; }  // extended result code
  bool is_constraint() const;
  bool is_unique_violation() const;
  bool is_foreign_key_violation() const;
  // Another connection (another process on the file) held the lock past the busy timeout.
  bool is_busy() const;

 private:
  int code_;
};

class Statement {
 public:
  Statement(sqlite3* db, sqlite3_stmt* stmt) : db_(db), stmt_(stmt) {}
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Parameters are 1-based, as in SQLite.
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view text);
  Statement& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
  Statement& bind(int index, const std::string& text) {
    return bind(index, std::string_view(text));
  }
  Statement& bind_blob(int index, std::span<const std::byte> data);
  Statement& bind_null(int index);
  Statement& bind(int index, const std::optional<double>& value);
  Statement& bind(int index, const std::optional<std::int64_t>& value);
  Statement& bind(int index, const std::optional<std::string>& value);

  bool step();  // true while a row is available
  void run();   // steps to completion (for statements without rows)

  std::int64_t int64(int col) const;
  double real(int col) const;
  std::string text(int col) const;
  std::span<const std::byte> blob(int col) const;
  bool is_null(int col) const;
  std::optional<double> optional_real(int col) const;
  std::optional<std::int64_t> optional_int64(int col) const;
  std::optional<std::string> optional_text(int col) const;

  void reset();  // for reuse within one handle: rewinds and clears the bindings

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_;
};

// A cached statement, reset and cleared when the handle goes out of scope.
class StatementHandle {
 public:
  explicit StatementHandle(Statement& s) : s_(&s) {}
  ~StatementHandle();
  StatementHandle(const StatementHandle&) = delete;
  StatementHandle& operator=(const StatementHandle&) = delete;
  Statement* operator->() const { return s_; }
  Statement& operator*() const { return *s_; }

 private:
  Statement* s_;
};

// "SELECT <columns><rest>", built by appending (GCC 12 at -O3 reports a false -Warray-bounds
// for chains of std::string operator+ that start from a short literal).
std::string sql_select(std::string_view columns, std::string_view rest);

class Database {
 public:
  enum class Access { read_write, read_only };
  // read_write opens (creating if needed) with WAL journal, foreign keys on, a busy timeout,
  // synchronous=NORMAL. read_only opens an existing WAL database with query_only on: a reader
  // beside the writer.
  explicit Database(const std::string& path, Access access = Access::read_write);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(const std::string& sql);  // one or more statements, no results
  StatementHandle prepare(const std::string& sql);
  std::int64_t last_insert_rowid() const;
  int changes() const;
  const std::string& path() const { return path_; }
  sqlite3* raw() const { return db_; }

  // The write-ahead log after the last commit, in frames (pages). Counted on the writer only: its
  // WAL hook replaces SQLite's auto-checkpoint, so the Store checkpoints instead (store.hpp).
  int wal_frames() const { return wal_frames_; }
  enum class CheckpointMode { passive, restart };
  struct CheckpointResult {
    bool busy = false;            // restart: readers or the writer did not let go in time
    int log_frames = 0;           // in the WAL
    int checkpointed_frames = 0;  // of those, copied into the database file
    bool complete() const { return !busy && checkpointed_frames == log_frames; }
  };
  // sqlite3_wal_checkpoint_v2; a restart waits at most `wait` for readers and writers (instead of
  // the connection's busy timeout). DbError on anything but SQLITE_OK / SQLITE_BUSY.
  CheckpointResult checkpoint(CheckpointMode mode,
                              std::chrono::milliseconds wait = std::chrono::milliseconds{0});

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
  int wal_frames_ = 0;
  std::unordered_map<std::string, std::unique_ptr<Statement>> cache_;
};

// BEGIN IMMEDIATE ... COMMIT; rolls back in the destructor unless commit() ran.
// BEGIN IMMEDIATE ... COMMIT; inside another transaction on the same connection, a savepoint
// (commit releases it into the outer one, destruction without commit rolls back to it).
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  Database& db_;
  bool done_ = false;
  std::string savepoint_;  // empty: the outermost transaction
};

}  // namespace vvt::server
