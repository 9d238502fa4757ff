// Job workers run their numerics at a lower scheduling priority than the thread that started
// them (the HTTP side), so requests are answered promptly while jobs run.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "job_repository.hpp"
#include "job_runner.hpp"
#include "server_test_support.hpp"
#include "thread_priority.hpp"

namespace vvt::server::testing {
namespace {

TEST(JobPriority, WorkersRunNicerThanTheThreadThatStartedThem) {
  const auto dir = make_temp_dir();
  const int caller_nice = current_thread_nice();
  std::atomic<int> nice_in_job{-100};
  {
    Store store((dir / "jobs.db").string());
    const auto jobs = make_sqlite_job_repository(store);
    Metrics metrics;
    JobRunner runner(*jobs, metrics, {.workers = 1});
    runner.set_executor("identify", [&](const JobInput&) -> JobCommit {
      nice_in_job = current_thread_nice();
      return [] { return nlohmann::json::object(); };
    });
    const auto id = store.write([](Database& db) {
      db.prepare(
            "INSERT INTO jobs(kind, status, request, created_at) VALUES ('identify', 'queued', "
            "'{}', '2026-01-01T00:00:00Z')")
          ->run();
      return db.last_insert_rowid();
    });
    runner.start();
    runner.enqueue(id);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    std::string status;
    while (std::chrono::steady_clock::now() < deadline) {
      status = store.write([id](Database& db) {
        auto s = db.prepare("SELECT status FROM jobs WHERE id = ?");
        s->bind(1, id);
        s->step();
        return s->text(0);
      });
      if (status == "succeeded" || status == "failed") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    EXPECT_EQ(status, "succeeded");
    runner.stop();
#ifdef __linux__
    const int expected = std::min(19, caller_nice + kWorkerNiceIncrement);
    EXPECT_EQ(nice_in_job.load(), expected);
    EXPECT_EQ(runner.worker_nice(), expected);
    if (caller_nice < 19) {
      EXPECT_GT(nice_in_job.load(), caller_nice);
    }
#endif
  }
  // Only the workers were lowered, not the thread that runs the HTTP side.
  EXPECT_EQ(current_thread_nice(), caller_nice);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vvt::server::testing
