#include "pg/pg_connection.hpp"

#include <libpq-fe.h>

#include <charconv>
#include <cstring>
#include <limits>
#include <memory>

#include "io_thread.hpp"

namespace vvt::server::pg {

namespace {

void refuse_io_thread_pg() {
  if (on_io_thread()) throw std::logic_error("SQL on an I/O thread");
}

std::string trimmed(const char* message) {
  std::string s = message != nullptr ? message : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The result's error as PgError (with SQLSTATE and the statement's position when the server gave
// them), or nothing when it succeeded.
void check_result(PGconn* conn, PGresult* r, const std::string& sql) {
  const ExecStatusType st = r != nullptr ? PQresultStatus(r) : PGRES_FATAL_ERROR;
  if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK || st == PGRES_EMPTY_QUERY) return;
  std::string message = r != nullptr ? trimmed(PQresultErrorMessage(r)) : "";
  if (message.empty()) message = trimmed(PQerrorMessage(conn));
  const char* state = r != nullptr ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
  std::string head = sql.substr(0, 120);
  if (sql.size() > head.size()) head += "...";
  PgError e(message + " (in: " + head + ")", state != nullptr ? state : "");
  PQclear(r);
  throw e;
}

// Where a URL points, for messages, without a password.
std::string describe(PGconn* conn) {
  const char* host = PQhost(conn);
  const char* port = PQport(conn);
  const char* db = PQdb(conn);
  return std::string(host ? host : "?") + ":" + (port ? port : "?") + "/" + (db ? db : "?");
}

}  // namespace

PgParam::PgParam(double v) {
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);  // shortest round trip
  text_.emplace(buffer, ec == std::errc() ? end : buffer);
}

PgParam PgParam::bytes(std::span<const std::byte> data) {
  PgParam p(std::string_view(reinterpret_cast<const char*>(data.data()), data.size()));
  p.binary_ = true;
  return p;
}

PgResult::~PgResult() {
  PQclear(r_);
}

PgResult& PgResult::operator=(PgResult&& o) noexcept {
  if (this != &o) {
    PQclear(r_);
    r_ = o.r_;
    o.r_ = nullptr;
  }
  return *this;
}

int PgResult::rows() const {
  return PQntuples(r_);
}
int PgResult::columns() const {
  return PQnfields(r_);
}

std::int64_t PgResult::affected() const {
  const char* n = PQcmdTuples(r_);
  return (n == nullptr || *n == '\0') ? 0 : std::atoll(n);
}

bool PgResult::is_null(int row, int col) const {
  if (row < 0 || row >= rows() || col < 0 || col >= columns()) {
    throw PgError("result has no cell (" + std::to_string(row) + ", " + std::to_string(col) + ")",
                  "");
  }
  return PQgetisnull(r_, row, col) != 0;
}

const char* PgResult::cell(int row, int col) const {
  if (is_null(row, col)) {
    throw PgError(std::string("column ") + PQfname(r_, col) + " is NULL", "");
  }
  return PQgetvalue(r_, row, col);
}

std::int64_t PgResult::int64(int row, int col) const {
  const char* v = cell(row, col);
  std::int64_t out = 0;
  const char* end = v + std::strlen(v);
  auto [ptr, ec] = std::from_chars(v, end, out);
  if (ec != std::errc() || ptr != end) {
    throw PgError(std::string("column ") + PQfname(r_, col) + ": '" + v + "' is not an integer",
                  "");
  }
  return out;
}

double PgResult::real(int row, int col) const {
  const char* v = cell(row, col);
  double out = 0;
  const char* end = v + std::strlen(v);
  auto [ptr, ec] = std::from_chars(v, end, out);
  if (ec != std::errc() || ptr != end) {
    // from_chars does not read PostgreSQL's spellings of the non-finite values.
    if (std::strcmp(v, "NaN") == 0) return std::numeric_limits<double>::quiet_NaN();
    if (std::strcmp(v, "Infinity") == 0) return std::numeric_limits<double>::infinity();
    if (std::strcmp(v, "-Infinity") == 0) return -std::numeric_limits<double>::infinity();
    throw PgError(std::string("column ") + PQfname(r_, col) + ": '" + v + "' is not a number", "");
  }
  return out;
}

bool PgResult::boolean(int row, int col) const {
  const char* v = cell(row, col);
  if (std::strcmp(v, "t") == 0) return true;
  if (std::strcmp(v, "f") == 0) return false;
  throw PgError(std::string("column ") + PQfname(r_, col) + ": '" + v + "' is not a boolean", "");
}

std::string PgResult::text(int row, int col) const {
  const char* v = cell(row, col);
  return std::string(v, static_cast<size_t>(PQgetlength(r_, row, col)));
}

std::vector<std::byte> PgResult::bytes(int row, int col) const {
  const char* v = cell(row, col);
  size_t n = 0;
  unsigned char* raw = PQunescapeBytea(reinterpret_cast<const unsigned char*>(v), &n);
  if (raw == nullptr) throw PgError(std::string("column ") + PQfname(r_, col) + ": bad bytea", "");
  const std::unique_ptr<unsigned char, decltype(&PQfreemem)> owned(raw, &PQfreemem);
  const auto* first = reinterpret_cast<const std::byte*>(raw);
  return std::vector<std::byte>(first, first + n);
}

std::optional<std::int64_t> PgResult::optional_int64(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return int64(row, col);
}
std::optional<double> PgResult::optional_real(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return real(row, col);
}
std::optional<std::string> PgResult::optional_text(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return text(row, col);
}

PgConnection::PgConnection(const std::string& url) {
  refuse_io_thread_pg();
  // Parse first, so that a malformed URL is reported as such rather than as a failed connection.
  char* parse_error = nullptr;
  PQconninfoOption* options = PQconninfoParse(url.c_str(), &parse_error);
  if (options == nullptr) {
    std::string why = parse_error != nullptr ? trimmed(parse_error) : "out of memory";
    PQfreemem(parse_error);
    throw PgError("invalid PostgreSQL URL: " + why, "");
  }
  PQconninfoFree(options);
  conn_ = PQconnectdb(url.c_str());
  if (conn_ == nullptr) throw PgError("cannot allocate a PostgreSQL connection", "");
  where_ = describe(conn_);
  if (PQstatus(conn_) != CONNECTION_OK) {
    std::string why = trimmed(PQerrorMessage(conn_));
    PQfinish(conn_);
    conn_ = nullptr;
    throw PgError("cannot connect to PostgreSQL at " + where_ + ": " + why, "08001");
  }
  // The server's NOTICEs ("relation already exists, skipping") are not the user's business.
  PQsetNoticeProcessor(
      conn_, [](void*, const char*) {}, nullptr);
}

PgConnection::~PgConnection() {
  if (conn_ != nullptr) PQfinish(conn_);
}

void PgConnection::exec(const std::string& sql) {
  refuse_io_thread_pg();
  PGresult* r = PQexec(conn_, sql.c_str());
  check_result(conn_, r, sql);
  PQclear(r);
}

PgResult PgConnection::query(const std::string& sql, std::span<const PgParam> params) {
  refuse_io_thread_pg();
  std::vector<const char*> values;
  std::vector<int> lengths, formats;
  for (const auto& p : params) {
    values.push_back(p.value() ? p.value()->data() : nullptr);
    lengths.push_back(p.value() ? static_cast<int>(p.value()->size()) : 0);
    formats.push_back(p.binary() ? 1 : 0);
  }
  PGresult* r = PQexecParams(conn_, sql.c_str(), static_cast<int>(params.size()), nullptr,
                             values.data(), lengths.data(), formats.data(), 0);
  check_result(conn_, r, sql);
  return PgResult(r);
}

bool PgConnection::ok() const {
  return conn_ != nullptr && PQstatus(conn_) == CONNECTION_OK;
}

bool PgConnection::in_transaction() const {
  const PGTransactionStatusType st = PQtransactionStatus(conn_);
  return st == PQTRANS_INTRANS || st == PQTRANS_INERROR || st == PQTRANS_ACTIVE;
}

bool PgConnection::in_failed_transaction() const {
  return PQtransactionStatus(conn_) == PQTRANS_INERROR;
}

PgTransaction::PgTransaction(PgConnection& c, Isolation isolation) : c_(c) {
  if (c_.in_transaction()) {
    throw std::logic_error("PgTransaction: a transaction is already open on this connection");
  }
  switch (isolation) {
    case Isolation::read_committed:
      c_.exec("BEGIN");
      break;
    case Isolation::repeatable_read:
      c_.exec("BEGIN ISOLATION LEVEL REPEATABLE READ");
      break;
    case Isolation::serializable:
      c_.exec("BEGIN ISOLATION LEVEL SERIALIZABLE");
      break;
  }
}

PgTransaction::~PgTransaction() {
  if (done_) return;
  try {
    if (c_.ok()) c_.exec("ROLLBACK");
  } catch (...) {  // a destructor: a broken connection has rolled back anyway
  }
}

void PgTransaction::commit() {
  // COMMIT of a failed transaction "succeeds" as a ROLLBACK: say so instead.
  if (c_.in_failed_transaction()) {
    throw PgError("the transaction failed earlier and was rolled back, not committed", "25P02");
  }
  c_.exec("COMMIT");
  done_ = true;
}

}  // namespace vvt::server::pg
