#pragma once
// The --db of a test server on either backend: a SQLite file in the test's folder, or a fresh
// database of the test process's private PostgreSQL server (tests/support/postgres_server.hpp),
// so that one REST test runs on both. The PostgreSQL server migrates it itself at start.

#include <gtest/gtest.h>

#include <filesystem>
#include <ostream>
#include <string>

#include "postgres_server.hpp"

namespace vvt::integration {

enum class DbBackend { sqlite, postgresql };

inline void PrintTo(DbBackend b, std::ostream* os) {
  *os << (b == DbBackend::sqlite ? "sqlite" : "postgresql");
}

inline std::string db_backend_name(const ::testing::TestParamInfo<DbBackend>& param) {
  return param.param == DbBackend::sqlite ? "sqlite" : "postgresql";
}

// A SQLite path under dir, or a new PostgreSQL database's URL; "" with *why_not set when
// PostgreSQL is not installed (the test then skips).
inline std::string test_database(DbBackend backend, const std::filesystem::path& dir,
                                 const std::string& name, std::string* why_not) {
  if (backend == DbBackend::sqlite) return (dir / (name + ".db")).string();
  auto* server = ::vvt::testing::PostgresServer::shared(why_not);
  return server != nullptr ? server->create_database() : "";
}

}  // namespace vvt::integration
