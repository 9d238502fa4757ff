#pragma once
// A thin RAII layer over libpq: one connection from a URL, statements with $1.. parameters (sent
// as text, bytea as binary), results read by typed accessors, and transactions that roll back
// unless committed. Errors become PgError with the SQLSTATE, so that callers can map constraint
// violations to 409 as with SQLite's DbError. As with Store, no SQL runs on an I/O thread
// (std::logic_error). libpq's types stay in the .cpp.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

struct pg_conn;
struct pg_result;

namespace vvt::server::pg {

class PgError : public std::runtime_error {
 public:
  PgError(const std::string& what, std::string sqlstate)
      : std::runtime_error(what), sqlstate_(std::move(sqlstate)) {}
  // Five characters ("23505"); empty when the server sent none (a lost connection, a libpq error).
  const std::string& sqlstate() const { return sqlstate_; }
  bool is_unique_violation() const { return sqlstate_ == "23505"; }
  bool is_foreign_key_violation() const { return sqlstate_ == "23503"; }
  bool is_constraint() const { return sqlstate_.starts_with("23"); }
  // Serialization failure or deadlock: the transaction may be retried.
  bool is_retryable() const { return sqlstate_ == "40001" || sqlstate_ == "40P01"; }

 private:
  std::string sqlstate_;
};

// One parameter: NULL, or text, or bytes (bytea, sent in binary).
class PgParam {
 public:
  PgParam(std::nullptr_t) {}  // NOLINT: implicit by design, as are the others
  PgParam(std::int64_t v) : text_(std::to_string(v)) {}
  PgParam(int v) : text_(std::to_string(v)) {}
  PgParam(double v);
  PgParam(bool v) : text_(v ? "true" : "false") {}
  PgParam(std::string_view v) : text_(v) {}
  PgParam(const char* v) : text_(v) {}
  PgParam(const std::string& v) : text_(v) {}
  template <class T>
  PgParam(const std::optional<T>& v) {
    if (v) *this = PgParam(*v);
  }
  static PgParam bytes(std::span<const std::byte> data);

  const std::optional<std::string>& value() const { return text_; }
  bool binary() const { return binary_; }

 private:
  std::optional<std::string> text_;
  bool binary_ = false;
};

// The rows of one statement (text format). Accessors throw PgError on NULL or a malformed value.
class PgResult {
 public:
  explicit PgResult(pg_result* r) : r_(r) {}
  ~PgResult();
  PgResult(PgResult&& o) noexcept : r_(o.r_) { o.r_ = nullptr; }
  PgResult& operator=(PgResult&& o) noexcept;
  PgResult(const PgResult&) = delete;
  PgResult& operator=(const PgResult&) = delete;

  int rows() const;
  int columns() const;
  std::int64_t affected() const;  // rows changed by INSERT/UPDATE/DELETE
  bool is_null(int row, int col) const;
  std::int64_t int64(int row, int col) const;
  double real(int row, int col) const;
  bool boolean(int row, int col) const;
  std::string text(int row, int col) const;
  std::vector<std::byte> bytes(int row, int col) const;  // a bytea column
  std::optional<std::int64_t> optional_int64(int row, int col) const;
  std::optional<double> optional_real(int row, int col) const;
  std::optional<std::string> optional_text(int row, int col) const;

 private:
  const char* cell(int row, int col) const;  // non-NULL, bounds checked
  pg_result* r_;
};

class PgConnection {
 public:
  // url: postgresql://USER@HOST:PORT/DB (or libpq's key=value form). PgError when it is malformed
  // or the server cannot be reached, naming the URL without its password.
  explicit PgConnection(const std::string& url);
  ~PgConnection();
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  // One or more statements without parameters (migrations); results are dropped.
  void exec(const std::string& sql);
  // One statement with $1.. parameters.
  PgResult query(const std::string& sql, std::span<const PgParam> params = {});
  template <class... A>
  PgResult query_with(const std::string& sql, const A&... args) {
    const PgParam params[] = {PgParam(args)...};
    return query(sql, params);
  }
  // True when the connection is usable (not broken by a lost server).
  bool ok() const;
  // Whether a transaction is open (BEGIN without COMMIT/ROLLBACK).
  bool in_transaction() const;
  // Whether the open transaction has failed (only ROLLBACK is accepted until it ends).
  bool in_failed_transaction() const;

 private:
  pg_conn* conn_ = nullptr;
  std::string where_;  // host:port/db for messages
};

// BEGIN ... COMMIT; rolls back in the destructor unless commit() ran. Not nestable: a
// PostgreSQL unit of work is one transaction on one connection.
class PgTransaction {
 public:
  enum class Isolation { read_committed, repeatable_read, serializable };
  explicit PgTransaction(PgConnection& c, Isolation isolation = Isolation::read_committed);
  ~PgTransaction();
  PgTransaction(const PgTransaction&) = delete;
  PgTransaction& operator=(const PgTransaction&) = delete;
  void commit();

 private:
  PgConnection& c_;
  bool done_ = false;
};

}  // namespace vvt::server::pg
