// The libpq wrapper against a real PostgreSQL: typed parameters and results, SQLSTATE errors,
// transactions, bad URLs, and the I/O-thread guard.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "io_thread.hpp"
#include "pg/pg_connection.hpp"
#include "postgres_server.hpp"

namespace vvt::server::pg {
namespace {

TEST(PgConnection, TypedParametersRoundTrip) {
  VVT_REQUIRE_POSTGRES(server);
  PgConnection c(server->create_database());
  const std::string text = "it's \"quoted\", ünïcode, ;-- and a\nnewline";
  const std::vector<std::byte> blob = {std::byte{0}, std::byte{0xff}, std::byte{'\\'}, std::byte{0},
                                       std::byte{'x'}};
  const std::optional<std::int64_t> none;
  auto r = c.query_with("SELECT $1::bigint, $2::float8, $3::float8, $4::text, $5::bigint, $6::bool",
                        std::int64_t{-9007199254740993}, 0.1, 1e300, text, none, true);
  ASSERT_EQ(r.rows(), 1);
  EXPECT_EQ(r.int64(0, 0), -9007199254740993);
  EXPECT_EQ(r.real(0, 1), 0.1);  // bit for bit: shortest round-trip text both ways
  EXPECT_EQ(r.real(0, 2), 1e300);
  EXPECT_EQ(r.text(0, 3), text);
  EXPECT_TRUE(r.is_null(0, 4));
  EXPECT_EQ(r.optional_int64(0, 4), std::nullopt);
  EXPECT_THROW((void)r.int64(0, 4), PgError) << "NULL read as a number";
  EXPECT_TRUE(r.boolean(0, 5));
  EXPECT_THROW((void)r.text(0, 6), PgError) << "a column that is not there";

  const PgParam bytes[] = {PgParam::bytes(blob)};
  auto b = c.query("SELECT $1::bytea, length($1::bytea)", bytes);
  EXPECT_EQ(b.bytes(0, 0), blob);
  EXPECT_EQ(b.int64(0, 1), 5);

  auto nan = c.query("SELECT 'NaN'::float8, '-Infinity'::float8");
  EXPECT_TRUE(std::isnan(nan.real(0, 0)));
  EXPECT_EQ(nan.real(0, 1), -std::numeric_limits<double>::infinity());
}

TEST(PgConnection, ErrorsCarryTheSqlstate) {
  VVT_REQUIRE_POSTGRES(server);
  PgConnection c(server->create_database());
  c.exec("CREATE TABLE p (id bigint PRIMARY KEY); CREATE TABLE q (p bigint REFERENCES p(id))");
  c.query_with("INSERT INTO p VALUES ($1)", 1);
  try {
    c.query_with("INSERT INTO p VALUES ($1)", 1);
    FAIL() << "a duplicate key was accepted";
  } catch (const PgError& e) {
    EXPECT_TRUE(e.is_unique_violation()) << e.sqlstate();
    EXPECT_TRUE(e.is_constraint());
    EXPECT_NE(std::string(e.what()).find("INSERT INTO p"), std::string::npos) << e.what();
  }
  try {
    c.query_with("INSERT INTO q VALUES ($1)", 2);
    FAIL() << "a dangling reference was accepted";
  } catch (const PgError& e) {
    EXPECT_TRUE(e.is_foreign_key_violation()) << e.sqlstate();
  }
  try {
    c.exec("SELEC 1");
    FAIL() << "a syntax error was accepted";
  } catch (const PgError& e) {
    EXPECT_EQ(e.sqlstate(), "42601");
    EXPECT_FALSE(e.is_constraint());
  }
  EXPECT_EQ(c.query_with("UPDATE p SET id = id + $1", 10).affected(), 1);
}

TEST(PgConnection, TransactionsCommitOrRollBack) {
  VVT_REQUIRE_POSTGRES(server);
  PgConnection c(server->create_database());
  c.exec("CREATE TABLE t (x bigint UNIQUE)");
  {
    PgTransaction tx(c);
    c.query_with("INSERT INTO t VALUES ($1)", 1);
    EXPECT_THROW(PgTransaction nested(c), std::logic_error);
  }  // not committed
  EXPECT_EQ(c.query("SELECT count(*) FROM t").int64(0, 0), 0);
  {
    PgTransaction tx(c, PgTransaction::Isolation::serializable);
    c.query_with("INSERT INTO t VALUES ($1)", 2);
    tx.commit();
  }
  EXPECT_EQ(c.query("SELECT count(*) FROM t").int64(0, 0), 1);
  {
    // A failed statement aborts the transaction; commit() must say so, not pretend.
    PgTransaction tx(c);
    c.query_with("INSERT INTO t VALUES ($1)", 3);
    EXPECT_THROW(c.query_with("INSERT INTO t VALUES ($1)", 2), PgError);
    EXPECT_THROW(tx.commit(), PgError);
  }
  EXPECT_FALSE(c.in_transaction());
  EXPECT_EQ(c.query("SELECT count(*) FROM t").int64(0, 0), 1) << "the failed transaction's row";
}

TEST(PgConnection, BadUrlsAreClearErrors) {
  VVT_REQUIRE_POSTGRES(server);
  try {
    PgConnection c("postgresql://vvt@127.0.0.1:5432/db?nosuchoption=1");
    FAIL() << "an unknown option was accepted";
  } catch (const PgError& e) {
    EXPECT_NE(std::string(e.what()).find("invalid PostgreSQL URL"), std::string::npos) << e.what();
  }
  // A port where nothing listens: the message names host, port and database, not a password.
  const std::string url = "postgresql://vvt:secret@127.0.0.1:1/nodb";
  try {
    PgConnection c(url);
    FAIL() << "connected to port 1";
  } catch (const PgError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("cannot connect to PostgreSQL at 127.0.0.1:1/nodb"), std::string::npos)
        << what;
    EXPECT_EQ(what.find("secret"), std::string::npos) << what;
  }
  try {
    PgConnection c(server->url("no_such_database"));
    FAIL() << "connected to a database that does not exist";
  } catch (const PgError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_database"), std::string::npos) << e.what();
  }
}

TEST(PgConnection, RefusesToRunOnAnIoThread) {
  VVT_REQUIRE_POSTGRES(server);
  PgConnection c(server->create_database());
  const IoThreadMark mark;
  EXPECT_THROW(c.query("SELECT 1"), std::logic_error);
  EXPECT_THROW(c.exec("SELECT 1"), std::logic_error);
  EXPECT_THROW(PgConnection(server->url()), std::logic_error);
}

}  // namespace
}  // namespace vvt::server::pg
