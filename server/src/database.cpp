#include "database.hpp"

#include <sqlite3.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

namespace vvt::server {

namespace {

// How long a statement waits for another connection's lock before SQLITE_BUSY.
constexpr int kBusyTimeoutMs = 5000;

[[noreturn]] void fail(sqlite3* db, int rc, const std::string& context) {
  const int extended = db ? sqlite3_extended_errcode(db) : rc;
  const char* message = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  throw DbError(context + ": " + message, extended);
}

void check(sqlite3* db, int rc, const char* context) {
  if (rc != SQLITE_OK) fail(db, rc, context);
}

}  // namespace

bool DbError::is_constraint() const {
  return (code_ & 0xff) == SQLITE_CONSTRAINT;
}
bool DbError::is_unique_violation() const {
  return code_ == SQLITE_CONSTRAINT_UNIQUE || code_ == SQLITE_CONSTRAINT_PRIMARYKEY;
}
bool DbError::is_foreign_key_violation() const {
  // ON DELETE RESTRICT is run as a trigger action: SQLite reports it as SQLITE_CONSTRAINT_TRIGGER
  // with the foreign key's message, not as SQLITE_CONSTRAINT_FOREIGNKEY.
  return code_ == SQLITE_CONSTRAINT_FOREIGNKEY ||
         (code_ == SQLITE_CONSTRAINT_TRIGGER &&
          std::string_view(what()).find("FOREIGN KEY constraint failed") != std::string_view::npos);
}
bool DbError::is_busy() const {
  return (code_ & 0xff) == SQLITE_BUSY || (code_ & 0xff) == SQLITE_LOCKED;
}

Statement& Statement::bind(int index, std::int64_t value) {
  check(db_, sqlite3_bind_int64(stmt_, index, value), "bind");
  return *this;
}
Statement& Statement::bind(int index, double value) {
  check(db_, sqlite3_bind_double(stmt_, index, value), "bind");
  return *this;
}
Statement& Statement::bind(int index, std::string_view text) {
  check(db_,
        sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
        "bind");
  return *this;
}
Statement& Statement::bind_blob(int index, std::span<const std::byte> data) {
  check(db_, sqlite3_bind_blob64(stmt_, index, data.data(), data.size(), SQLITE_TRANSIENT), "bind");
  return *this;
}
Statement& Statement::bind_null(int index) {
  check(db_, sqlite3_bind_null(stmt_, index), "bind");
  return *this;
}
Statement& Statement::bind(int index, const std::optional<double>& value) {
  return value ? bind(index, *value) : bind_null(index);
}
Statement& Statement::bind(int index, const std::optional<std::int64_t>& value) {
  return value ? bind(index, *value) : bind_null(index);
}
Statement& Statement::bind(int index, const std::optional<std::string>& value) {
  return value ? bind(index, std::string_view(*value)) : bind_null(index);
}

Statement::~Statement() {
  sqlite3_finalize(stmt_);
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_, rc, "step");
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::int64_t Statement::int64(int col) const {
  return sqlite3_column_int64(stmt_, col);
}
double Statement::real(int col) const {
  return sqlite3_column_double(stmt_, col);
}
std::string Statement::text(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<size_t>(n)) : std::string();
}
std::span<const std::byte> Statement::blob(int col) const {
  const void* p = sqlite3_column_blob(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  if (!p) return {};
  return {static_cast<const std::byte*>(p), static_cast<size_t>(n)};
}
bool Statement::is_null(int col) const {
  return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
}
std::optional<double> Statement::optional_real(int col) const {
  if (is_null(col)) return std::nullopt;
  return real(col);
}
std::optional<std::int64_t> Statement::optional_int64(int col) const {
  if (is_null(col)) return std::nullopt;
  return int64(col);
}
std::optional<std::string> Statement::optional_text(int col) const {
  if (is_null(col)) return std::nullopt;
  return text(col);
}

StatementHandle::~StatementHandle() {
  s_->reset();
}

Database::Database(const std::string& path, Access access) : path_(path) {
  const bool writer = access == Access::read_write;
  const int flags = writer ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE : SQLITE_OPEN_READWRITE;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    throw DbError("cannot open database '" + path + "': " + message, rc);
  }
  sqlite3_extended_result_codes(db_, 1);
  sqlite3_busy_timeout(db_, kBusyTimeoutMs);
  // WAL lets readers go on beside the writer; SQLite answers with the mode it is in, which is not
  // WAL where the file system cannot share memory (some network mounts). The mode is kept in the
  // file, so a reader only asks.
  std::string mode;
  {
    auto answer = prepare(writer ? "PRAGMA journal_mode=WAL" : "PRAGMA journal_mode");
    mode = answer->step() ? answer->text(0) : std::string("(no answer)");
  }
  if (mode != "wal") {
    cache_.clear();  // the destructor does not run for a throwing constructor
    sqlite3_close(db_);
    db_ = nullptr;
    throw DbError("cannot use '" + path + "': journal_mode=WAL was refused (the file stays in '" +
                      mode + "' mode)",
                  SQLITE_CANTOPEN);
  }
  exec(writer ? "PRAGMA foreign_keys=ON; PRAGMA synchronous=NORMAL;" : "PRAGMA query_only=ON;");
  if (writer) {
    // SQLite's auto-checkpoint runs inside COMMIT and silently does nothing (SQLITE_LOCKED) while
    // any statement of the connection is still stepping; the WAL then never restarts and grows
    // without bound. The hook only counts; the Store checkpoints once its statements are reset.
    sqlite3_wal_hook(
        db_,
        [](void* self, sqlite3*, const char*, int frames) {
          static_cast<Database*>(self)->wal_frames_ = frames;
          return SQLITE_OK;
        },
        this);
  }
}

Database::CheckpointResult Database::checkpoint(CheckpointMode mode,
                                                std::chrono::milliseconds wait) {
  CheckpointResult result;
  const bool restart = mode == CheckpointMode::restart;
  if (restart) sqlite3_busy_timeout(db_, static_cast<int>(wait.count()));  // passive never waits
  const int rc = sqlite3_wal_checkpoint_v2(
      db_, nullptr, restart ? SQLITE_CHECKPOINT_RESTART : SQLITE_CHECKPOINT_PASSIVE,
      &result.log_frames, &result.checkpointed_frames);
  if (restart) sqlite3_busy_timeout(db_, kBusyTimeoutMs);
  if (rc == SQLITE_BUSY) {
    result.busy = true;
  } else if (rc == SQLITE_OK && restart) {
    wal_frames_ = 0;  // the next commit writes from the log's start
  } else if (rc != SQLITE_OK) {
    throw DbError(std::string("checkpoint: ") + sqlite3_errmsg(db_), sqlite3_extended_errcode(db_));
  }
  return result;
}

Database::~Database() {
  cache_.clear();  // statements must be finalized before the connection closes
  sqlite3_close(db_);
}

void Database::exec(const std::string& sql) {
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message);
  if (rc != SQLITE_OK) {
    std::string text = message ? message : sqlite3_errstr(rc);
    sqlite3_free(message);
    throw DbError("exec: " + text, sqlite3_extended_errcode(db_));
  }
}

StatementHandle Database::prepare(const std::string& sql) {
  auto it = cache_.find(sql);
  if (it == cache_.end()) {
    sqlite3_stmt* stmt = nullptr;
    const int rc = sqlite3_prepare_v3(db_, sql.c_str(), static_cast<int>(sql.size()),
                                      SQLITE_PREPARE_PERSISTENT, &stmt, nullptr);
    check(db_, rc, "prepare");
    auto owned = std::unique_ptr<Statement>(new Statement(db_, stmt));
    it = cache_.emplace(sql, std::move(owned)).first;
  }
  return StatementHandle(*it->second);
}

std::int64_t Database::last_insert_rowid() const {
  return sqlite3_last_insert_rowid(db_);
}
int Database::changes() const {
  return sqlite3_changes(db_);
}

Transaction::Transaction(Database& db) : db_(db) {
  if (sqlite3_get_autocommit(db_.raw()) != 0) {
    db_.exec("BEGIN IMMEDIATE");
    return;
  }
  static std::atomic<std::uint64_t> next{0};
  savepoint_ = "nested_" + std::to_string(++next);
  db_.exec("SAVEPOINT " + savepoint_);
}
Transaction::~Transaction() {
  if (!done_) {
    try {
      if (savepoint_.empty()) {
        db_.exec("ROLLBACK");
      } else {
        db_.exec("ROLLBACK TO " + savepoint_);
        db_.exec("RELEASE " + savepoint_);
      }
    } catch (...) {
      // The transaction may already have been rolled back by SQLite itself.
    }
  }
}
void Transaction::commit() {
  db_.exec(savepoint_.empty() ? std::string("COMMIT") : "RELEASE " + savepoint_);
  done_ = true;
}

std::string sql_select(std::string_view columns, std::string_view rest) {
  std::string sql;
  sql.reserve(7 + columns.size() + rest.size());
  sql.append("SELECT ").append(columns).append(rest);
  return sql;
}

}  // namespace vvt::server
