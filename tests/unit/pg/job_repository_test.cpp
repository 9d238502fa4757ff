// JobRepository's behaviour, the same tests against both backends: SQLite (the Store on a
// temporary file) and PostgreSQL (a pool on a fresh database of the test server). Then what only
// replicas sharing a PostgreSQL database do: claim the same job at once.

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "both_backends.hpp"
#include "job_repository.hpp"
#include "pg/pg_job_repository.hpp"
#include "postgres_server.hpp"

namespace vvt::server {
namespace {

using nlohmann::json;

class JobRepositoryTest : public BothBackends<JobRepository> {
 protected:
  JobRepositoryTest() : BothBackends(make_sqlite_job_repository, pg::make_pg_job_repository) {}

  JobRecord submit(const std::string& kind = "identify") {
    return jobs_->create(json{{"kind", kind}, {"n", 1}}, std::nullopt);
  }
  std::unique_ptr<JobRepository>& jobs_ = repo;
};

TEST_P(JobRepositoryTest, CreateGetAndListWithFiltersAndPages) {
  const auto a = submit("identify");
  const auto b = jobs_->create(json{{"kind", "design"}, {"x", "é"}}, a.id);
  submit("identify");
  EXPECT_EQ(a.status, "queued");
  EXPECT_EQ(a.request, (json{{"kind", "identify"}, {"n", 1}}));
  EXPECT_TRUE(a.result.is_null());
  EXPECT_FALSE(a.cancel_requested);
  EXPECT_FALSE(a.created_at.empty());
  const auto got = jobs_->get(b.id);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->kind, "design");
  EXPECT_EQ(got->rerun_of, a.id);
  EXPECT_EQ(got->request.at("x"), "é");
  EXPECT_FALSE(jobs_->get(b.id + 100));

  auto all = jobs_->list(std::nullopt, std::nullopt, 2, 0);
  EXPECT_EQ(all.total, 3);
  ASSERT_EQ(all.items.size(), 2u);
  EXPECT_LT(all.items[0].id, all.items[1].id);
  EXPECT_EQ(jobs_->list(std::nullopt, std::nullopt, 2, 2).items.size(), 1u);
  auto identify = jobs_->list(std::nullopt, std::string("identify"), 10, 0);
  EXPECT_EQ(identify.total, 2);
  EXPECT_EQ(jobs_->list(std::string("running"), std::nullopt, 10, 0).total, 0);
  // A kind the schema does not know is refused by its check.
  EXPECT_ANY_THROW(jobs_->create(json{{"kind", "bogus"}}, std::nullopt));
}

TEST_P(JobRepositoryTest, ClaimOnceThenProgressAndFinish) {
  const auto j = submit();
  auto claimed = jobs_->claim(j.id, "r1", 1000);
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->kind, "identify");
  EXPECT_EQ(claimed->request.at("n"), 1);
  EXPECT_FALSE(jobs_->claim(j.id, "r2", 1000)) << "claimed twice";
  auto running = *jobs_->get(j.id);
  EXPECT_EQ(running.status, "running");
  EXPECT_TRUE(running.started_at);
  jobs_->set_progress(j.id, 0.5);
  EXPECT_DOUBLE_EQ(jobs_->get(j.id)->progress, 0.5);
  EXPECT_EQ(jobs_->finish(j.id, "r2",
                          [] {
                            return json{{"never", true}};
                          }),
            JobRepository::Finish::lease_lost)
      << "another replica's job";
  EXPECT_EQ(jobs_->finish(j.id, "r1",
                          [] {
                            return json{{"model_id", 7}};
                          }),
            JobRepository::Finish::succeeded);
  const auto done = *jobs_->get(j.id);
  EXPECT_EQ(done.status, "succeeded");
  EXPECT_DOUBLE_EQ(done.progress, 1.0);
  EXPECT_EQ(done.result, (json{{"model_id", 7}}));
  EXPECT_TRUE(done.finished_at);
  jobs_->set_progress(j.id, 0.2);  // only while running
  EXPECT_DOUBLE_EQ(jobs_->get(j.id)->progress, 1.0);
}

TEST_P(JobRepositoryTest, AThrowingCommitLeavesTheJobRunning) {
  const auto j = submit(), other = submit();
  ASSERT_TRUE(jobs_->claim(j.id, "r1", 1000));
  // What the commit wrote through a repository is part of the finish's transaction: undone too.
  EXPECT_THROW(jobs_->finish(j.id, "r1",
                             [&]() -> json {
                               jobs_->stopped(other.id, "failed", "written by the commit");
                               throw std::runtime_error("disk");
                             }),
               std::runtime_error);
  EXPECT_EQ(jobs_->get(j.id)->status, "running");
  EXPECT_EQ(jobs_->get(other.id)->status, "queued") << "the commit's write stayed";
  jobs_->failed(j.id, "numbers went bad", "numerical");
  const auto f = *jobs_->get(j.id);
  EXPECT_EQ(f.status, "failed");
  EXPECT_EQ(f.error, "numbers went bad");
  EXPECT_EQ(f.error_code, "numerical");
}

TEST_P(JobRepositoryTest, CancelQueuedRunningFinishedAndMissing) {
  const auto q = submit();
  auto c = jobs_->cancel(q.id);
  EXPECT_EQ(c.kind, JobRepository::Cancel::cancelled);
  ASSERT_TRUE(c.job);
  EXPECT_EQ(c.job->status, "cancelled");
  EXPECT_FALSE(jobs_->claim(q.id, "r1", 1000)) << "a cancelled job was claimed";
  EXPECT_EQ(jobs_->cancel(q.id).kind, JobRepository::Cancel::finished);
  EXPECT_EQ(jobs_->cancel(q.id + 100).kind, JobRepository::Cancel::not_found);

  const auto r = submit();
  ASSERT_TRUE(jobs_->claim(r.id, "r1", 1000));
  auto requested = jobs_->cancel(r.id);
  EXPECT_EQ(requested.kind, JobRepository::Cancel::requested);
  EXPECT_EQ(requested.job->status, "running");
  EXPECT_TRUE(requested.job->cancel_requested);
  EXPECT_EQ(jobs_->finish(r.id, "r1", [] { return json::object(); }),
            JobRepository::Finish::cancelled);
  EXPECT_EQ(jobs_->get(r.id)->status, "cancelled");

  // An executor failing after a cancel request ends cancelled, without the code.
  const auto f = submit();
  ASSERT_TRUE(jobs_->claim(f.id, "r1", 1000));
  jobs_->cancel(f.id);
  jobs_->failed(f.id, "stopped on request", "internal");
  EXPECT_EQ(jobs_->get(f.id)->status, "cancelled");
  EXPECT_EQ(jobs_->get(f.id)->error_code, std::nullopt);

  const auto s = submit();
  jobs_->stopped(s.id, "failed", "the time limit ran out");
  EXPECT_EQ(jobs_->get(s.id)->status, "failed");
  EXPECT_EQ(jobs_->get(s.id)->error, "the time limit ran out");
}

TEST_P(JobRepositoryTest, RecoverFailsOnlyTheReplicasOwnRunningJobs) {
  const auto mine = submit(), theirs = submit(), queued1 = submit(), queued2 = submit();
  ASSERT_TRUE(jobs_->claim(mine.id, "r1", 1000));
  ASSERT_TRUE(jobs_->claim(theirs.id, "r2", 1000));
  EXPECT_EQ(jobs_->recover("r1"), (std::vector<std::int64_t>{queued1.id, queued2.id}));
  const auto m = *jobs_->get(mine.id);
  EXPECT_EQ(m.status, "failed");
  EXPECT_NE(m.error.value_or("").find("interrupted"), std::string::npos);
  EXPECT_EQ(jobs_->get(theirs.id)->status, "running") << "another live replica's job";
}

TEST_P(JobRepositoryTest, HeartbeatRenewsItsLeasesAndFailsExpiredOnes) {
  const auto a = submit(), b = submit();
  ASSERT_TRUE(jobs_->claim(a.id, "alive", 100));
  ASSERT_TRUE(jobs_->claim(b.id, "dead", 100));
  // At t=150 "alive" renews to 160; "dead" (expired at 100) is failed.
  EXPECT_EQ(jobs_->heartbeat("alive", 150, 10), 1);
  EXPECT_EQ(jobs_->get(a.id)->status, "running");
  const auto d = *jobs_->get(b.id);
  EXPECT_EQ(d.status, "failed");
  EXPECT_NE(d.error.value_or("").find("replica dead"), std::string::npos) << d.error.value_or("");
  EXPECT_EQ(jobs_->finish(b.id, "dead", [] { return json::object(); }),
            JobRepository::Finish::lease_lost);
  EXPECT_EQ(jobs_->heartbeat("alive", 159, 10), 0) << "renewed at 150, not expired";
  EXPECT_EQ(jobs_->heartbeat("other", 200, 10), 1) << "alive stopped renewing";
}

TEST_P(JobRepositoryTest, ClaimNextTakesTheOldestQueuedAndSkipsCancelledAndRunning) {
  const auto a = submit(), b = submit(), c = submit(), d = submit();
  ASSERT_TRUE(jobs_->claim(a.id, "r0", 1000));
  jobs_->cancel(b.id);
  auto first = jobs_->claim_next("r1", 1000);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->id, c.id);
  EXPECT_EQ(first->kind, "identify");
  EXPECT_EQ(first->request.at("n"), 1);
  const auto running = *jobs_->get(c.id);
  EXPECT_EQ(running.status, "running");
  EXPECT_TRUE(running.started_at);
  auto second = jobs_->claim_next("r2", 1000);
  ASSERT_TRUE(second);
  EXPECT_EQ(second->id, d.id);
  EXPECT_FALSE(jobs_->claim_next("r1", 1000)) << "nothing is queued";
  EXPECT_EQ(jobs_->get(b.id)->status, "cancelled");
  // The lease is the claimer's: another replica's finish is refused, a heartbeat past it fails it.
  EXPECT_EQ(jobs_->finish(d.id, "r1", [] { return json::object(); }),
            JobRepository::Finish::lease_lost);
  EXPECT_EQ(jobs_->heartbeat("r9", 1001, 10), 3) << "a, c and d expired at 1000";
}

TEST_P(JobRepositoryTest, ThreadsClaimingNextAtOnceGetEveryJobExactlyOnce) {
  constexpr int kThreads = 4, kJobs = 50;
  std::vector<std::int64_t> ids;
  for (int i = 0; i < kJobs; ++i) ids.push_back(submit().id);
  std::vector<std::vector<std::int64_t>> got(kThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    threads.emplace_back([&, i] {
      std::string replica_id = std::to_string(i);
      replica_id.insert(0, 1, 'r');
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();
      while (auto job = jobs_->claim_next(replica_id, 1000)) got[i].push_back(job->id);
    });
  }
  for (auto& t : threads) t.join();
  std::vector<std::int64_t> all;
  int threads_with_jobs = 0;
  for (const auto& g : got) {
    // Each thread's claims come in id order (the oldest first).
    EXPECT_TRUE(std::is_sorted(g.begin(), g.end()));
    threads_with_jobs += g.empty() ? 0 : 1;
    all.insert(all.end(), g.begin(), g.end());
  }
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all, ids) << "every job claimed exactly once";
  EXPECT_GT(threads_with_jobs, 1) << "the claims were not concurrent";
  EXPECT_EQ(jobs_->list(std::string("running"), std::nullopt, 100, 0).total, kJobs);
}

INSTANTIATE_TEST_SUITE_P(Backends, JobRepositoryTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

TEST(PgPool, AConnectionTheServerDroppedIsReplaced) {
  VVT_REQUIRE_POSTGRES(server);
  const std::string url = server->create_database();
  pg::PgPool pool(url, 1);
  auto pid = [&] {
    return pool.transaction(
        [](pg::PgConnection& c) { return c.query("SELECT pg_backend_pid()").int64(0, 0); });
  };
  const auto first = pid();
  pg::PgConnection admin(url);
  ASSERT_TRUE(admin.query_with("SELECT pg_terminate_backend($1)", first).boolean(0, 0));
  // libpq learns of the loss on the next use: that one call fails, the one after it reconnects.
  std::int64_t second = 0;
  try {
    second = pid();
  } catch (const pg::PgError&) {
    second = pid();
  }
  EXPECT_NE(second, first);
  EXPECT_EQ(pid(), second) << "the new connection is kept";
}

TEST(PgJobRepository, ReplicasClaimingOneJobAtOnceGetItOnce) {
  std::string why_not;
  const std::string url = fresh_pg_database(&why_not);
  if (url.empty()) GTEST_SKIP() << "PostgreSQL not available: " << why_not;
  constexpr int kReplicas = 4, kJobs = 20;
  std::vector<std::unique_ptr<pg::PgPool>> pools;
  std::vector<std::unique_ptr<JobRepository>> replicas;
  for (int i = 0; i < kReplicas; ++i) {
    pools.push_back(std::make_unique<pg::PgPool>(url, 2));
    replicas.push_back(pg::make_pg_job_repository(*pools.back()));
  }
  std::vector<std::int64_t> ids;
  for (int i = 0; i < kJobs; ++i) {
    ids.push_back(replicas[0]->create(json{{"kind", "analyze"}}, std::nullopt).id);
  }
  std::vector<int> wins(kReplicas, 0);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kReplicas; ++i) {
    threads.emplace_back([&, i] {
      // Appended, not "r" + ...: GCC 12 at -O3 reports a false -Wstringop-overflow for that.
      std::string replica_id = std::to_string(i);
      replica_id.insert(0, 1, 'r');
      ready.fetch_add(1);
      while (ready.load() < kReplicas) std::this_thread::yield();
      for (auto id : ids) {
        if (replicas[i]->claim(id, replica_id, 1000)) ++wins[i];
      }
    });
  }
  for (auto& t : threads) t.join();
  int total = 0;
  for (int w : wins) total += w;
  EXPECT_EQ(total, kJobs) << "every job claimed exactly once";
  EXPECT_EQ(replicas[1]->list(std::string("running"), std::nullopt, 100, 0).total, kJobs);
}

TEST(PgJobRepository, ClaimNextSkipsAJobAnotherReplicaIsClaimingWithoutWaiting) {
  std::string why_not;
  const std::string url = fresh_pg_database(&why_not);
  if (url.empty()) GTEST_SKIP() << "PostgreSQL not available: " << why_not;
  pg::PgPool pool(url, 2);
  const auto jobs = pg::make_pg_job_repository(pool);
  const auto a = jobs->create(json{{"kind", "analyze"}}, std::nullopt);
  const auto b = jobs->create(json{{"kind", "analyze"}}, std::nullopt);
  // Another replica's claim in progress: its transaction holds the oldest job's row lock.
  pg::PgConnection other(url);
  other.query("BEGIN");
  other.query_with("SELECT id FROM jobs WHERE id = $1 FOR UPDATE", a.id);
  const auto started = std::chrono::steady_clock::now();
  const auto next = jobs->claim_next("r1", 1000);
  const auto waited = std::chrono::steady_clock::now() - started;
  ASSERT_TRUE(next);
  EXPECT_EQ(next->id, b.id) << "the locked job was not skipped";
  EXPECT_LT(waited, std::chrono::seconds(1)) << "waited for the other replica's lock";
  EXPECT_FALSE(jobs->claim_next("r1", 1000)) << "a is still locked";
  other.query("ROLLBACK");
  const auto after = jobs->claim_next("r1", 1000);
  ASSERT_TRUE(after);
  EXPECT_EQ(after->id, a.id);
}

}  // namespace
}  // namespace vvt::server
