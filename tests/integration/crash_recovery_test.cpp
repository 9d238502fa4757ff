// SIGKILL during a CSV import and during a job, then restart: the database passes
// integrity_check, nothing half-written is visible, the interrupted job is marked failed and can be
// re-run. VVT_TEST_HOLD_MS makes the server hold the import transaction open / pause a running
// job, so that the kill lands at exactly that moment (found by polling, never by sleeping).

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <future>

#include "experiment_fixture.hpp"
#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

std::string query_text(const std::string& db_path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr);
  sqlite3_stmt* s = nullptr;
  std::string out;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) == SQLITE_OK &&
      sqlite3_step(s) == SQLITE_ROW) {
    const auto* t = sqlite3_column_text(s, 0);
    out = t ? reinterpret_cast<const char*>(t) : "";
  }
  sqlite3_finalize(s);
  sqlite3_close(db);
  return out;
}

// Polls GET /metrics until the gauge line appears.
bool wait_for_metric(client::HttpClient& c, const std::string& line, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (c.get("/metrics").body.find(line) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(CrashRecovery, KillDuringCsvImportLeavesNoHalfWrittenExperiment) {
  const auto dir = temp_dir();
  const std::string db = (dir / "crash.db").string();
  const std::string csv = synthetic_experiment_csv(11);
  {
    ServerProcess server(db, {{"VVT_TEST_HOLD_MS", "60000"}});
    auto importer = std::async(std::launch::async, [&] {
      try {
        auto c = server.client();
        return c.post_csv("/api/v1/experiments", csv).status;
      } catch (const std::exception&) {
        return -1;  // the kill cuts the connection
      }
    });
    auto observer = server.client();
    ASSERT_TRUE(wait_for_metric(observer, "vvt_imports_in_progress 1", std::chrono::seconds(120)));
    server.kill_now();
    EXPECT_EQ(importer.get(), -1);
  }
  EXPECT_EQ(query_text(db, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(query_text(db, "SELECT COUNT(*) FROM experiments"), "0");
  EXPECT_EQ(query_text(db, "SELECT COUNT(*) FROM sample_chunks"), "0");
  {
    ServerProcess server(db);
    auto c = server.client();
    EXPECT_EQ(c.get("/api/v1/experiments").json()["total"], 0);
    EXPECT_EQ(c.post_csv("/api/v1/experiments", csv).status, 201);  // the store still works
    server.terminate();
  }
  EXPECT_EQ(query_text(db, "PRAGMA integrity_check"), "ok");
  std::filesystem::remove_all(dir);
}

TEST(CrashRecovery, KillDuringAJobMarksItFailedAndItCanBeRerun) {
  const auto dir = temp_dir();
  const std::string db = (dir / "crash-job.db").string();
  std::int64_t job_id = 0;
  {
    ServerProcess server(db);
    auto c = server.client();
    auto e = c.post_csv("/api/v1/experiments", synthetic_experiment_csv(9));
    ASSERT_EQ(e.status, 201) << e.body;
    server.terminate();
  }
  {
    ServerProcess server(db, {{"VVT_TEST_HOLD_MS", "60000"}});
    auto c = server.client();
    auto submitted = c.post_json(
        "/api/v1/jobs",
        {{"kind", "identify"}, {"experiment_id", 1}, {"params", {{"markov", 20}, {"order", 2}}}});
    ASSERT_EQ(submitted.status, 202) << submitted.body;
    job_id = submitted.json()["id"];
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    std::string status;
    while (std::chrono::steady_clock::now() < deadline && status != "running") {
      status = c.get("/api/v1/jobs/" + std::to_string(job_id)).json()["status"];
      if (status != "running") std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_EQ(status, "running");
    server.kill_now();
  }
  EXPECT_EQ(query_text(db, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(query_text(db, "SELECT COUNT(*) FROM models"), "0");
  {
    ServerProcess server(db);
    auto c = server.client();
    const json job = c.get("/api/v1/jobs/" + std::to_string(job_id)).json();
    EXPECT_EQ(job["status"], "failed");
    EXPECT_NE(job["error"].get<std::string>().find("interrupted"), std::string::npos);
    EXPECT_TRUE(job["result"].is_null());
    auto rerun = c.request("POST", "/api/v1/jobs/" + std::to_string(job_id) + "/rerun");
    ASSERT_EQ(rerun.status, 202) << rerun.body;
    const json again = wait_for_job(c, rerun.json()["id"]);
    EXPECT_EQ(again["status"], "succeeded") << again.dump();
    EXPECT_EQ(again["rerun_of"], job_id);
    ASSERT_TRUE(again["result"].contains("model_id"));
    EXPECT_EQ(
        c.get("/api/v1/models/" + std::to_string(again["result"]["model_id"].get<int>())).status,
        200);
    EXPECT_EQ(server.terminate(), 0);
  }
  EXPECT_EQ(query_text(db, "PRAGMA integrity_check"), "ok");
  std::filesystem::remove_all(dir);
}

TEST(CrashRecovery, RefusesToStartOnANewerDatabase) {
  const auto dir = temp_dir();
  const std::string db = (dir / "newer.db").string();
  {
    ServerProcess server(db);
    server.terminate();
  }
  sqlite3* handle = nullptr;
  sqlite3_open(db.c_str(), &handle);
  sqlite3_exec(handle, "INSERT INTO schema_migrations VALUES (9999, '9999_future', 'x')", nullptr,
               nullptr, nullptr);
  sqlite3_close(handle);
  EXPECT_THROW(ServerProcess{db}, std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vvt::integration
