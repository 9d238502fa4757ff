// Another process holding the database file's write lock (a backup tool, a sqlite3 shell left in
// a transaction): a write past the server's busy timeout (5 s) is answered 503 with Retry-After,
// writes nothing, and reads go on meanwhile (WAL). Once the lock is gone the same write succeeds.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <chrono>
#include <filesystem>

#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

TEST(DatabaseBusy, AWriteBehindAnotherProcesssLockIs503WithRetryAfterAndWritesNothing) {
  const auto dir = temp_dir();
  const std::string db = (dir / "busy.db").string();
  ServerProcess server(db);
  auto c = server.client();
  ASSERT_EQ(c.post_json("/api/v1/families", {{"name", "before"}}).status, 201);

  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr), SQLITE_OK);

  const auto t0 = std::chrono::steady_clock::now();
  auto refused = c.post_json("/api/v1/families", {{"name", "blocked"}});
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(refused.status, 503) << refused.body;
  EXPECT_EQ(refused.headers["retry-after"], "1");
  EXPECT_EQ(refused.headers["content-type"], "application/problem+json");
  EXPECT_NE(refused.json().value("detail", "").find("locked"), std::string::npos) << refused.body;
  EXPECT_GE(waited, 4.5) << "the server gave up before its busy timeout";
  // Readers are not blocked by the writer's lock.
  auto listed = c.get("/api/v1/families");
  ASSERT_EQ(listed.status, 200);
  EXPECT_EQ(listed.json()["total"], 1);

  ASSERT_EQ(sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(other);
  EXPECT_EQ(c.post_json("/api/v1/families", {{"name", "after"}}).status, 201);
  EXPECT_EQ(c.get("/api/v1/families").json()["total"], 2) << "the refused write left a row";
  EXPECT_EQ(server.terminate(), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vvt::integration
