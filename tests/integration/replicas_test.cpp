// Two real vvt-server replicas on one PostgreSQL database share the job queue: a job submitted to
// either is run exactly once, by whichever claims it first; a replica killed while running a job
// has it failed by the other once its lease runs out; its queued jobs run on the other; a token
// revoked through one is refused by the other within 1 s. Skipped where PostgreSQL is missing.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "experiment_fixture.hpp"
#include "postgres_server.hpp"
#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;
using ReplicaClock = std::chrono::steady_clock;

// job id -> how many times the log at path records its start.
std::map<std::int64_t, int> jobs_started(const std::filesystem::path& path) {
  std::map<std::int64_t, int> out;
  std::ifstream in(path);
  const std::regex started(R"re("event":"job_started".*"job_id":(\d+))re");
  std::string line;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, started)) ++out[std::stoll(m[1])];
  }
  return out;
}

class Replicas : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why_not;
    auto* pg = ::vvt::testing::PostgresServer::shared(&why_not);
    if (pg == nullptr) GTEST_SKIP() << "PostgreSQL not available: " << why_not;
    dir_ = temp_dir();
    url_ = pg->create_database();
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }

  // A replica on the shared database, logging JSON lines to <dir>/<id>.log.
  std::unique_ptr<ServerProcess> replica(const std::string& id, std::vector<std::string> args = {},
                                         std::map<std::string, std::string> env = {}) {
    std::vector<std::string> all = {"--replica-id", id,    "--job-poll-ms", "100",
                                    "--log-format", "json"};
    all.insert(all.end(), args.begin(), args.end());
    return std::make_unique<ServerProcess>(url_, env, all, log(id).string());
  }
  std::filesystem::path log(const std::string& id) const { return dir_ / (id + ".log"); }

  // Through a replica of its own that then stops (a's hold would hold the import too).
  std::int64_t import_experiment() {
    auto setup = replica("setup");
    auto c = setup->client();
    const auto id = import_experiment(c);
    EXPECT_EQ(setup->terminate(), 0);
    return id;
  }
  static std::int64_t import_experiment(client::HttpClient& c) {
    auto e = c.post_csv("/api/v1/experiments", synthetic_experiment_csv(9));
    EXPECT_EQ(e.status, 201) << e.body;
    return e.json().value("id", 0);
  }
  static std::int64_t submit(client::HttpClient& c, std::int64_t experiment_id) {
    const json request = {{"kind", "identify"},
                          {"experiment_id", experiment_id},
                          {"params", {{"markov", 20}, {"order", 2}}}};
    auto submitted = c.post_json("/api/v1/jobs", request);
    EXPECT_EQ(submitted.status, 202) << submitted.body;
    return submitted.json().value("id", 0);
  }
  static json wait_while(client::HttpClient& c, std::int64_t id, const std::string& status,
                         std::chrono::seconds timeout) {
    const auto deadline = ReplicaClock::now() + timeout;
    json job;
    do {
      job = c.get("/api/v1/jobs/" + std::to_string(id)).json();
      if (job["status"] != status) return job;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    } while (ReplicaClock::now() < deadline);
    return job;
  }

  std::filesystem::path dir_;
  std::string url_;
};

TEST_F(Replicas, JobsSubmittedThroughBothAreEachRunExactlyOnceAndBothRunSome) {
  auto a = replica("a");
  auto b = replica("b");
  auto ca = a->client();
  auto cb = b->client();
  const auto experiment_id = import_experiment(ca);
  constexpr int kJobs = 100;
  std::vector<std::int64_t> ids;
  const auto t0 = ReplicaClock::now();
  for (int i = 0; i < kJobs; ++i) ids.push_back(submit(i % 2 == 0 ? ca : cb, experiment_id));
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const json job = wait_for_job(i % 2 == 0 ? cb : ca, ids[i], std::chrono::seconds(120));
    ASSERT_EQ(job["status"], "succeeded") << job.dump();
  }
  const double seconds = std::chrono::duration<double>(ReplicaClock::now() - t0).count();
  std::cout << kJobs << " jobs on two replicas (2 workers each): " << seconds << " s, "
            << kJobs / seconds << " jobs/s\n";
  EXPECT_EQ(ca.get("/api/v1/models").json()["total"], kJobs) << "one model per job";
  EXPECT_EQ(a->terminate(), 0);
  EXPECT_EQ(b->terminate(), 0);
  const auto by_a = jobs_started(log("a")), by_b = jobs_started(log("b"));
  for (const auto id : ids) {
    const int runs = (by_a.contains(id) ? by_a.at(id) : 0) + (by_b.contains(id) ? by_b.at(id) : 0);
    EXPECT_EQ(runs, 1) << "job " << id << " started " << runs << " times";
  }
  EXPECT_GT(by_a.size(), 0u) << "replica a ran none";
  EXPECT_GT(by_b.size(), 0u) << "replica b ran none";
  std::cout << "replica a ran " << by_a.size() << ", b ran " << by_b.size() << "\n";
}

TEST_F(Replicas, AKilledReplicasJobIsFailedByTheOtherWithinTheLeaseAndItsQueueRunsThere) {
  const auto experiment_id = import_experiment();
  // a: one worker whose jobs hold for a minute; b: no hold. Leases of 2 s.
  auto a = replica("a", {"--workers", "1", "--job-lease-s", "2"}, {{"VVT_TEST_HOLD_MS", "60000"}});
  auto ca = a->client();
  const auto held = submit(ca, experiment_id);
  ASSERT_EQ(wait_while(ca, held, "queued", std::chrono::seconds(30))["status"], "running");
  const auto stranded = submit(ca, experiment_id);  // a's only worker is busy: stays queued
  auto b = replica("b", {"--job-lease-s", "2"});
  auto cb = b->client();
  const json ran = wait_for_job(cb, stranded, std::chrono::seconds(60));
  EXPECT_EQ(ran["status"], "succeeded") << ran.dump();
  EXPECT_EQ(jobs_started(log("b")).count(stranded), 1u) << "b did not run a's queued job";
  // b's start-up recovery and heartbeats leave a live replica's running job alone.
  EXPECT_EQ(cb.get("/api/v1/jobs/" + std::to_string(held)).json()["status"], "running");

  a->kill_now();
  const auto killed = ReplicaClock::now();
  const json failed = wait_while(cb, held, "running", std::chrono::seconds(30));
  const double seconds = std::chrono::duration<double>(ReplicaClock::now() - killed).count();
  std::cout << "a's job failed by b " << seconds << " s after a was killed (lease 2 s)\n";
  EXPECT_EQ(failed["status"], "failed") << failed.dump();
  const std::string error = failed.value("error", "");
  EXPECT_NE(error.find("replica a running the job stopped renewing its lease"), std::string::npos)
      << error;
  // The lease (2 s, renewed every 0.67 s), whole seconds in the database, b's beat (0.67 s).
  EXPECT_LT(seconds, 4.5);
  EXPECT_EQ(cb.post_json("/api/v1/jobs/" + std::to_string(held) + "/rerun", json::object()).status,
            202)
      << "re-runnable";
  EXPECT_EQ(b->terminate(), 0);
}

TEST_F(Replicas, AJobCancelledThroughTheOtherReplicaStopsWithinAHeartbeat) {
  const auto experiment_id = import_experiment();
  // Leases of 3 s: a beat every second.
  auto a = replica("a", {"--job-lease-s", "3"}, {{"VVT_TEST_HOLD_MS", "60000"}});
  auto ca = a->client();
  const auto id = submit(ca, experiment_id);
  ASSERT_EQ(wait_while(ca, id, "queued", std::chrono::seconds(30))["status"], "running");
  auto b = replica("b", {"--job-lease-s", "3"});
  auto cb = b->client();
  const auto t0 = ReplicaClock::now();
  ASSERT_EQ(cb.request("POST", "/api/v1/jobs/" + std::to_string(id) + "/cancel").status, 200);
  const json job = wait_while(cb, id, "running", std::chrono::seconds(30));
  const double seconds = std::chrono::duration<double>(ReplicaClock::now() - t0).count();
  std::cout << "a stopped the job cancelled through b after " << seconds << " s\n";
  EXPECT_EQ(job["status"], "cancelled") << job.dump();
  EXPECT_LT(seconds, 2.0) << "not stopped by a's next beat (1 s)";
  EXPECT_EQ(a->terminate(), 0);
  EXPECT_EQ(b->terminate(), 0);
}

TEST_F(Replicas, ATokenRevokedThroughOneIsRefusedByTheOtherWithin1s) {
  auto a = replica("a");
  auto b = replica("b");
  auto ca = a->client();
  auto created = ca.post_json("/api/v1/tokens", {{"name", "viewer"}, {"role", "viewer"}});
  ASSERT_EQ(created.status, 201) << created.body;
  const std::string secret = created.json()["token"];
  const std::int64_t token_id = created.json()["id"];
  auto viewer_b = b->client(secret);
  ASSERT_EQ(viewer_b.get("/api/v1/whoami").status, 200);
  ASSERT_EQ(viewer_b.get("/api/v1/whoami").status, 200) << "cached";
  ASSERT_EQ(ca.del("/api/v1/tokens/" + std::to_string(token_id)).status, 204);
  const auto revoked = ReplicaClock::now();
  int status = 200;
  while (ReplicaClock::now() - revoked < std::chrono::seconds(3)) {
    status = viewer_b.get("/api/v1/whoami").status;
    if (status == 401) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const double ms =
      std::chrono::duration<double, std::milli>(ReplicaClock::now() - revoked).count();
  std::cout << "b refused the revoked token after " << ms << " ms\n";
  EXPECT_EQ(status, 401);
  EXPECT_LT(ms, 1000.0);
  EXPECT_EQ(a->client(secret).get("/api/v1/whoami").status, 401) << "a refuses it at once";
  EXPECT_EQ(a->terminate(), 0);
  EXPECT_EQ(b->terminate(), 0);
}

}  // namespace
}  // namespace vvt::integration
