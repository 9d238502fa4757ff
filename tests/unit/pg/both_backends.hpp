#pragma once
// A repository test against both backends: BothBackends<Repo> is a parameterised fixture whose
// SetUp makes a fresh SQLite store (a temporary file) or a fresh migrated PostgreSQL database with
// a pool (skipped where PostgreSQL is not installed), and `repo` the repository on it.

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <string>

#include "pg/pg_migrations.hpp"
#include "pg/pg_pool.hpp"
#include "postgres_server.hpp"
#include "store.hpp"

namespace vvt::server {

enum class Backend { sqlite, postgresql };

inline void PrintTo(Backend b, std::ostream* os) {
  *os << (b == Backend::sqlite ? "sqlite" : "postgresql");
}

// For INSTANTIATE_TEST_SUITE_P: the tests' names end in /sqlite and /postgresql.
inline std::string backend_name(const ::testing::TestParamInfo<Backend>& param) {
  return param.param == Backend::sqlite ? "sqlite" : "postgresql";
}

// A fresh migrated PostgreSQL database of the test server; empty with *why_not set when there is
// no PostgreSQL.
inline std::string fresh_pg_database(std::string* why_not) {
  auto* server = vvt::testing::PostgresServer::shared(why_not);
  if (server == nullptr) return "";
  const std::string url = server->create_database();
  pg::PgConnection c(url);
  pg::apply_pg_migrations(c, pg::embedded_postgresql_migrations());
  return url;
}

template <class Repo>
class BothBackends : public ::testing::TestWithParam<Backend> {
 protected:
  using SqliteFactory = std::function<std::unique_ptr<Repo>(Store&)>;
  using PgFactory = std::function<std::unique_ptr<Repo>(pg::PgPool&)>;

  BothBackends(SqliteFactory sqlite, PgFactory postgresql)
      : sqlite_(std::move(sqlite)), postgresql_(std::move(postgresql)) {}

  void SetUp() override {
    if (GetParam() == Backend::sqlite) {
      path_ = (std::filesystem::temp_directory_path() /
               ("vvt-both-" + std::to_string(::getpid()) + ".db"))
                  .string();
      store_ = std::make_unique<Store>(path_);
      repo = sqlite_(*store_);
      return;
    }
    std::string why_not;
    const std::string url = fresh_pg_database(&why_not);
    if (url.empty()) GTEST_SKIP() << "PostgreSQL not available: " << why_not;
    pool_ = std::make_unique<pg::PgPool>(url);
    repo = postgresql_(*pool_);
  }
  void TearDown() override {
    repo.reset();
    store_.reset();
    pool_.reset();
    if (!path_.empty()) {
      for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
    }
  }

  std::unique_ptr<Repo> repo;

 private:
  SqliteFactory sqlite_;
  PgFactory postgresql_;
  std::string path_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<pg::PgPool> pool_;
};

}  // namespace vvt::server
