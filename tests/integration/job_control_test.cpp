// A running job stopped from outside: cancelled on request, past its time limit, and at SIGTERM
// (drained when it finishes in time, stopped at the drain's deadline otherwise). VVT_TEST_HOLD_MS
// makes a running job wait before its computation; that wait is one of the job's checks, so the
// tests see how soon a check acts on the request.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "experiment_fixture.hpp"
#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

const json kIdentify = {
    {"kind", "identify"}, {"experiment_id", 1}, {"params", {{"markov", 20}, {"order", 2}}}};

class JobControlTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir();
    db_ = (dir_ / "jobs.db").string();
    ServerProcess server(db_);
    auto c = server.client();
    auto e = c.post_csv("/api/v1/experiments", synthetic_experiment_csv(9));
    ASSERT_EQ(e.status, 201) << e.body;
    ASSERT_EQ(server.terminate(), 0);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Polls (every 2 ms) until the job's status differs from `from`; returns the job.
  static json wait_status_change(client::HttpClient& c, std::int64_t id, const std::string& from,
                                 std::chrono::seconds timeout) {
    const auto deadline = Clock::now() + timeout;
    json job;
    do {
      job = c.get("/api/v1/jobs/" + std::to_string(id)).json();
      if (job["status"] != from) return job;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    } while (Clock::now() < deadline);
    return job;
  }

  static std::int64_t submit_running(client::HttpClient& c, const json& request) {
    auto submitted = c.post_json("/api/v1/jobs", request);
    EXPECT_EQ(submitted.status, 202) << submitted.body;
    const std::int64_t id = submitted.json().value("id", 0);
    const json job = wait_status_change(c, id, "queued", std::chrono::seconds(60));
    EXPECT_EQ(job["status"], "running") << job.dump();
    return id;
  }

  std::filesystem::path dir_;
  std::string db_;
};

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

TEST_F(JobControlTest, ACancelledRunningJobStopsWithin100msOfItsNextCheck) {
  ServerProcess server(db_, {{"VVT_TEST_HOLD_MS", "60000"}});
  auto c = server.client();
  const auto id = submit_running(c, kIdentify);
  const auto t0 = Clock::now();
  auto cancel = c.request("POST", "/api/v1/jobs/" + std::to_string(id) + "/cancel");
  ASSERT_EQ(cancel.status, 200) << cancel.body;
  EXPECT_TRUE(cancel.json()["cancel_requested"].get<bool>());
  const json job = wait_status_change(c, id, "running", std::chrono::seconds(70));
  const double elapsed = ms_since(t0);
  EXPECT_EQ(job["status"], "cancelled") << job.dump();
  EXPECT_EQ(job["error"], "cancelled on request");
  EXPECT_TRUE(job["result"].is_null());
  EXPECT_LT(elapsed, 100.0) << "the job went on for " << elapsed << " ms after the cancel";
  EXPECT_EQ(c.get("/api/v1/models").json()["total"], 0);
  // A finished job cannot be cancelled again; it can be re-run.
  EXPECT_EQ(c.request("POST", "/api/v1/jobs/" + std::to_string(id) + "/cancel").status, 409);
  EXPECT_EQ(server.terminate(), 0);
}

TEST_F(JobControlTest, AJobPastItsTimeLimitFailsNamingTheLimit) {
  ServerProcess server(db_, {{"VVT_TEST_HOLD_MS", "60000"}});
  auto c = server.client();
  json request = kIdentify;
  request["time_limit_s"] = 1;
  const auto t0 = Clock::now();
  const auto id = submit_running(c, request);
  const json job = wait_status_change(c, id, "running", std::chrono::seconds(70));
  const double elapsed = ms_since(t0);
  EXPECT_EQ(job["status"], "failed") << job.dump();
  EXPECT_NE(job.value("error", "").find("time limit of 1 s"), std::string::npos) << job.dump();
  EXPECT_GE(elapsed, 1000.0);
  EXPECT_LT(elapsed, 1500.0);
  EXPECT_EQ(c.get("/api/v1/models").json()["total"], 0);

  for (const json& bad : {json(0), json(86401), json("10"), json(1.5)}) {
    json r = kIdentify;
    r["time_limit_s"] = bad;
    auto refused = c.post_json("/api/v1/jobs", r);
    EXPECT_TRUE(refused.status == 400 || refused.status == 422) << bad << ": " << refused.body;
    EXPECT_EQ(refused.json().value("field", ""), "time_limit_s") << refused.body;
  }
  EXPECT_EQ(c.get("/api/v1/jobs").json()["total"], 1) << "a refused request created a job";
  EXPECT_EQ(server.terminate(), 0);
}

TEST_F(JobControlTest, SigtermLetsARunningJobFinishWithinTheDrain) {
  std::int64_t id = 0;
  {
    ServerProcess server(db_, {{"VVT_TEST_HOLD_MS", "1500"}}, {"--drain-timeout-s", "30"});
    auto c = server.client();
    id = submit_running(c, kIdentify);
    EXPECT_EQ(server.terminate(), 0);
  }
  ServerProcess server(db_);
  auto c = server.client();
  const json job = c.get("/api/v1/jobs/" + std::to_string(id)).json();
  EXPECT_EQ(job["status"], "succeeded") << job.dump();
  ASSERT_TRUE(job["result"].contains("model_id")) << job.dump();
  EXPECT_EQ(c.get("/api/v1/models").json()["total"], 1);
  EXPECT_EQ(server.terminate(), 0);
}

TEST_F(JobControlTest, SigtermStopsAJobAtTheDrainDeadlineAndItCanBeRerun) {
  std::int64_t id = 0;
  double stop_ms = 0;
  {
    ServerProcess server(db_, {{"VVT_TEST_HOLD_MS", "60000"}}, {"--drain-timeout-s", "1"});
    auto c = server.client();
    id = submit_running(c, kIdentify);
    const auto t0 = Clock::now();
    EXPECT_EQ(server.terminate(std::chrono::seconds(30)), 0);
    stop_ms = ms_since(t0);
  }
  EXPECT_GE(stop_ms, 1000.0);
  EXPECT_LT(stop_ms, 5000.0) << "the drain's deadline was not kept";
  ServerProcess server(db_);
  auto c = server.client();
  const json job = c.get("/api/v1/jobs/" + std::to_string(id)).json();
  EXPECT_EQ(job["status"], "failed") << job.dump();
  EXPECT_NE(job.value("error", "").find("the server shut down"), std::string::npos) << job.dump();
  EXPECT_EQ(c.get("/api/v1/models").json()["total"], 0);
  auto rerun = c.request("POST", "/api/v1/jobs/" + std::to_string(id) + "/rerun");
  ASSERT_EQ(rerun.status, 202) << rerun.body;
  EXPECT_EQ(wait_for_job(c, rerun.json()["id"])["status"], "succeeded");
  EXPECT_EQ(server.terminate(), 0);
}

// Two replicas on one database. A job that replica a runs is left alone by replica b while a
// renews its lease (every lease/3), however long b runs beside it; once a dies, b fails the job
// when its lease has run out (not at its own start, which before leases failed every running row).
TEST_F(JobControlTest, AnotherReplicasJobIsFailedOnlyWhenItsLeaseRunsOut) {
  const std::vector<std::string> lease = {"--job-lease-s", "2"};
  auto args = [&](const char* replica) {
    auto a = lease;
    a.insert(a.end(), {"--replica-id", replica});
    return a;
  };
  std::optional<ServerProcess> a;
  a.emplace(db_, std::map<std::string, std::string>{{"VVT_TEST_HOLD_MS", "60000"}}, args("a"));
  auto ca = a->client();
  const auto id = submit_running(ca, kIdentify);

  ServerProcess b(db_, {}, args("b"));
  auto cb = b.client();
  const std::string path = "/api/v1/jobs/" + std::to_string(id);
  EXPECT_EQ(cb.get(path).json()["status"], "running");           // b's start left it alone
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));  // > the lease: a renewed it
  EXPECT_EQ(cb.get(path).json()["status"], "running");

  a->kill_now();
  const auto killed = Clock::now();
  const json job = wait_status_change(cb, id, "running", std::chrono::seconds(20));
  EXPECT_EQ(job["status"], "failed") << job.dump();
  EXPECT_NE(job.value("error", "").find("lease"), std::string::npos) << job.dump();
  // At most the lease plus one heartbeat period of b, with slack for a loaded machine.
  EXPECT_LT(ms_since(killed), 2000 + 667 + 3000);
  auto rerun = cb.request("POST", path + "/rerun");
  EXPECT_EQ(rerun.status, 202) << rerun.body;
  EXPECT_EQ(b.terminate(), 0);
}

}  // namespace
}  // namespace vvt::integration
