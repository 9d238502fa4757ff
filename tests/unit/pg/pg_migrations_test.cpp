// PostgreSQL migrations against a real server: a fresh database reaches the newest version with
// the SQLite schema's tables and columns, replicas migrating at once apply each migration once, a
// newer schema is refused, and a failing migration leaves nothing behind.

#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "database.hpp"
#include "migrations.hpp"
#include "pg/pg_migrations.hpp"
#include "postgres_server.hpp"

namespace vvt::server::pg {
namespace {

using Columns = std::map<std::string, std::set<std::string>>;  // table -> column names

Columns pg_columns(PgConnection& c) {
  Columns out;
  auto r = c.query(
      "SELECT table_name, column_name FROM information_schema.columns WHERE table_schema = "
      "current_schema()");
  for (int i = 0; i < r.rows(); ++i) out[r.text(i, 0)].insert(r.text(i, 1));
  return out;
}

Columns sqlite_columns() {
  const auto path = std::filesystem::temp_directory_path() /
                    ("vvt-pg-twin-" + std::to_string(::getpid()) + ".db");
  Columns out;
  {
    Database db(path.string());
    apply_migrations(db, embedded_migrations());
    std::vector<std::string> tables;
    auto t = db.prepare(
        "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'");
    while (t->step()) tables.push_back(t->text(0));
    for (const auto& table : tables) {
      auto s = db.prepare("SELECT name FROM pragma_table_info(?)");
      s->bind(1, table);
      while (s->step()) out[table].insert(s->text(0));
    }
  }
  for (const char* suffix : {"", "-wal", "-shm"}) {
    std::filesystem::remove(path.string() + suffix);
  }
  return out;
}

int count(PgConnection& c, const std::string& sql) {
  return static_cast<int>(c.query(sql).int64(0, 0));
}

TEST(PgMigrations, AreTheTwinsOfTheSqliteMigrations) {
  const auto sqlite = embedded_migrations();
  const auto pg = embedded_postgresql_migrations();
  ASSERT_EQ(pg.size(), sqlite.size());
  for (size_t i = 0; i < pg.size(); ++i) {
    EXPECT_EQ(pg[i].version, sqlite[i].version);
    EXPECT_EQ(pg[i].name, sqlite[i].name);
  }
}

TEST(PgMigrations, FreshDatabaseReachesTheNewestVersionWithTheSqliteSchema) {
  VVT_REQUIRE_POSTGRES(server);
  PgConnection c(server->create_database());
  EXPECT_EQ(pg_schema_version(c), 0);
  const auto t0 = std::chrono::steady_clock::now();
  const int version = apply_pg_migrations(c, embedded_postgresql_migrations());
  const auto ms =
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
  std::cout << "[ timing ] PostgreSQL migrations 1.." << version
            << " on a fresh database: " << ms.count() << " ms\n";
  EXPECT_EQ(version, embedded_postgresql_migrations().back().version);
  EXPECT_EQ(pg_schema_version(c), version);
  EXPECT_EQ(count(c, "SELECT count(*) FROM schema_migrations"),
            static_cast<int>(embedded_postgresql_migrations().size()));
  // The same tables with the same columns as the SQLite schema.
  EXPECT_EQ(pg_columns(c), sqlite_columns());
  // Its checks are the final ones (0002 widened experiments', 0003 jobs').
  c.exec(
      "INSERT INTO jobs(kind, status, request, created_at) VALUES ('compare', 'queued', '{}', "
      "'t')");
  EXPECT_THROW(c.exec("INSERT INTO jobs(kind, status, request, created_at) VALUES ('bogus', "
                      "'queued', '{}', 't')"),
               PgError);
  // Running again changes nothing.
  EXPECT_EQ(apply_pg_migrations(c, embedded_postgresql_migrations()), version);
  EXPECT_EQ(count(c, "SELECT count(*) FROM schema_migrations"),
            static_cast<int>(embedded_postgresql_migrations().size()));
}

TEST(PgMigrations, ReplicasMigratingAtOnceApplyEachMigrationOnce) {
  VVT_REQUIRE_POSTGRES(server);
  const std::string url = server->create_database();
  // A slow first migration, so that without the lock the others would start it too (and fail on
  // CREATE TABLE, or insert its row twice).
  const Migration slow[] = {
      {1, "0001_slow",
       "CREATE TABLE applied (version integer); SELECT pg_sleep(0.3); "
       "INSERT INTO applied VALUES (1);"},
      {2, "0002_next", "INSERT INTO applied VALUES (2);"},
  };
  constexpr int kReplicas = 4;
  std::vector<int> versions(kReplicas, -1);
  std::vector<std::string> errors(kReplicas);
  std::vector<std::thread> threads;
  std::atomic<int> ready{0};
  for (int i = 0; i < kReplicas; ++i) {
    threads.emplace_back([&, i] {
      try {
        PgConnection c(url);
        ready.fetch_add(1);
        while (ready.load() < kReplicas) std::this_thread::yield();
        versions[i] = apply_pg_migrations(c, slow);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  for (int i = 0; i < kReplicas; ++i) {
    EXPECT_EQ(errors[i], "") << "replica " << i;
    EXPECT_EQ(versions[i], 2) << "replica " << i;
  }
  PgConnection c(url);
  EXPECT_EQ(count(c, "SELECT count(*) FROM applied WHERE version = 1"), 1);
  EXPECT_EQ(count(c, "SELECT count(*) FROM applied WHERE version = 2"), 1);
  EXPECT_EQ(count(c, "SELECT count(*) FROM schema_migrations"), 2);
  // The lock is released: nobody holds it now.
  EXPECT_EQ(count(c,
                  "SELECT count(*) FROM pg_locks WHERE locktype = 'advisory' AND database = "
                  "(SELECT oid FROM pg_database WHERE datname = current_database())"),
            0);

  // And the real schema, from fresh, by processes rather than threads would be no different for
  // the server; threads with their own sessions are what it sees.
  const std::string fresh = server->create_database();
  std::vector<std::thread> real;
  std::vector<int> real_versions(kReplicas, -1);
  for (int i = 0; i < kReplicas; ++i) {
    real.emplace_back([&, i] {
      try {
        PgConnection rc(fresh);
        real_versions[i] = apply_pg_migrations(rc, embedded_postgresql_migrations());
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
    });
  }
  for (auto& t : real) t.join();
  PgConnection fc(fresh);
  for (int i = 0; i < kReplicas; ++i) {
    EXPECT_EQ(errors[i], "") << "replica " << i;
    EXPECT_EQ(real_versions[i], embedded_postgresql_migrations().back().version);
  }
  EXPECT_EQ(count(fc, "SELECT count(*) FROM schema_migrations"),
            static_cast<int>(embedded_postgresql_migrations().size()));
}

TEST(PgMigrations, ANewerSchemaIsRefused) {
  VVT_REQUIRE_POSTGRES(server);
  PgConnection c(server->create_database());
  const int version = apply_pg_migrations(c, embedded_postgresql_migrations());
  c.query_with("INSERT INTO schema_migrations VALUES ($1, 'from_the_future', 'now')", version + 1);
  try {
    apply_pg_migrations(c, embedded_postgresql_migrations());
    FAIL() << "a newer schema was accepted";
  } catch (const MigrationError& e) {
    EXPECT_NE(std::string(e.what()).find("is newer than this server knows"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(pg_schema_version(c), version + 1);
}

TEST(PgMigrations, AFailingMigrationLeavesNothingBehind) {
  VVT_REQUIRE_POSTGRES(server);
  PgConnection c(server->create_database());
  const Migration good[] = {{1, "0001_a", "CREATE TABLE a (x integer);"}};
  const Migration bad[] = {
      {1, "0001_a", "CREATE TABLE a (x integer);"},
      {2, "0002_b",
       "CREATE TABLE b (x integer); INSERT INTO a VALUES (1); INSERT INTO nope "
       "VALUES (1);"},
  };
  ASSERT_EQ(apply_pg_migrations(c, good), 1);
  try {
    apply_pg_migrations(c, bad);
    FAIL() << "a failing migration was accepted";
  } catch (const MigrationError& e) {
    EXPECT_NE(std::string(e.what()).find("migration 0002_b failed"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nope"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(c.in_transaction());
  EXPECT_EQ(pg_schema_version(c), 1);
  EXPECT_FALSE(c.query("SELECT to_regclass('b') IS NOT NULL").boolean(0, 0)) << "table b stayed";
  EXPECT_EQ(count(c, "SELECT count(*) FROM a"), 0) << "its insert into a stayed";
  EXPECT_EQ(count(c,
                  "SELECT count(*) FROM pg_locks WHERE locktype = 'advisory' AND database = "
                  "(SELECT oid FROM pg_database WHERE datname = current_database())"),
            0)
      << "the migration lock was not released";
}

TEST(PgMigrations, AnOutOfOrderListIsRefused) {
  VVT_REQUIRE_POSTGRES(server);
  PgConnection c(server->create_database());
  const Migration list[] = {{2, "0002_b", "SELECT 1;"}, {1, "0001_a", "SELECT 1;"}};
  EXPECT_THROW(apply_pg_migrations(c, list), MigrationError);
  EXPECT_EQ(pg_schema_version(c), 0);
}

}  // namespace
}  // namespace vvt::server::pg
