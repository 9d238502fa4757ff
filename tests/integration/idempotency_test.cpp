// Idempotency-Key on the POSTs that create resources (server/src/idempotency.hpp), against a real
// server: a retried POST creates one resource and gets the first answer again, whoever retries
// and however many at once.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <set>
#include <thread>

#include "experiment_fixture.hpp"
#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

class IdempotencyTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = temp_dir(); }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  static client::HttpResponse post(client::HttpClient& c, const std::string& target,
                                   const json& body, const std::string& key) {
    return c.request("POST", target, body.dump(), "application/json", {{"Idempotency-Key", key}});
  }
  static client::HttpResponse post_csv(client::HttpClient& c, const std::string& csv,
                                       const std::string& key) {
    return c.request("POST", "/api/v1/experiments", csv, "text/csv", {{"Idempotency-Key", key}});
  }
  static json total(client::HttpClient& c, const std::string& what) {
    return c.get("/api/v1/" + what).json()["total"];
  }

  std::filesystem::path dir_;
};

const json kJob = {
    {"kind", "identify"}, {"experiment_id", 1}, {"params", {{"markov", 20}, {"order", 2}}}};

TEST_F(IdempotencyTest, ARetriedJobPostCreatesOneJobAndGetsTheFirstAnswer) {
  ServerProcess server((dir_ / "a.db").string());
  auto c = server.client();
  ASSERT_EQ(c.post_csv("/api/v1/experiments", synthetic_experiment_csv(9)).status, 201);

  auto first = post(c, "/api/v1/jobs", kJob, "job-7f3a");
  ASSERT_EQ(first.status, 202) << first.body;
  EXPECT_EQ(first.headers.count("idempotent-replayed"), 0u);
  auto again = post(c, "/api/v1/jobs", kJob, "job-7f3a");
  ASSERT_EQ(again.status, 202) << again.body;
  EXPECT_EQ(again.headers.at("idempotent-replayed"), "true");
  EXPECT_EQ(again.body, first.body) << "the replay is the first answer, byte for byte";
  EXPECT_EQ(total(c, "jobs"), 1);

  // The same key with another request is refused and creates nothing.
  json other = kJob;
  other["params"]["order"] = 3;
  auto reused = post(c, "/api/v1/jobs", other, "job-7f3a");
  EXPECT_EQ(reused.status, 422) << reused.body;
  EXPECT_EQ(reused.json().value("field", ""), "Idempotency-Key");
  EXPECT_EQ(total(c, "jobs"), 1);

  // Another key, or no key: a new job each time.
  EXPECT_EQ(post(c, "/api/v1/jobs", kJob, "job-8b21").status, 202);
  EXPECT_EQ(c.post_json("/api/v1/jobs", kJob).status, 202);
  EXPECT_EQ(total(c, "jobs"), 3);

  // Keys belong to the caller: another token's same key is its own.
  auto token = c.post_json("/api/v1/tokens", {{"name", "ops"}, {"role", "operator"}});
  ASSERT_EQ(token.status, 201) << token.body;
  auto ops = server.client(token.json()["token"].get<std::string>());
  auto theirs = post(ops, "/api/v1/jobs", kJob, "job-7f3a");
  EXPECT_EQ(theirs.status, 202) << theirs.body;
  EXPECT_EQ(theirs.headers.count("idempotent-replayed"), 0u);
  EXPECT_NE(theirs.json()["id"], first.json()["id"]);
  EXPECT_EQ(total(c, "jobs"), 4);

  // vvtctl passes the key (and a time limit) through.
  const std::string submit = std::string(VVTCTL_PATH) + " jobs submit --kind identify " +
                             "--experiment 1 --params '{\"markov\":20,\"order\":2}' " +
                             "--time-limit 30 --idempotency-key cli-1 --server " + server.url() +
                             " --token " + kAdminToken;
  const auto [code1, out1] = run_command(submit);
  ASSERT_EQ(code1, 0) << out1;
  const auto [code2, out2] = run_command(submit);
  ASSERT_EQ(code2, 0) << out2;
  EXPECT_EQ(json::parse(out1)["id"], json::parse(out2)["id"]);
  EXPECT_EQ(json::parse(out1)["request"]["time_limit_s"], 30);
  EXPECT_EQ(total(c, "jobs"), 5);
  EXPECT_EQ(server.terminate(), 0);
}

TEST_F(IdempotencyTest, AFailedRequestReleasesItsKeyAndBadKeysAreRefused) {
  ServerProcess server((dir_ / "b.db").string());
  auto c = server.client();
  auto missing = post(c, "/api/v1/jobs", kJob, "retry-me");  // experiment 1 does not exist yet
  EXPECT_EQ(missing.status, 422) << missing.body;
  ASSERT_EQ(c.post_csv("/api/v1/experiments", synthetic_experiment_csv(9)).status, 201);
  auto fixed = post(c, "/api/v1/jobs", kJob, "retry-me");
  EXPECT_EQ(fixed.status, 202) << "a failed request must not keep its key: " << fixed.body;

  for (const std::string& bad : {std::string(""), std::string(256, 'k'), std::string("caf\xc3\xa9"),
                                 std::string("two words"), std::string("\"\"")}) {
    auto refused = post(c, "/api/v1/jobs", kJob, bad);
    EXPECT_EQ(refused.status, 400) << "'" << bad << "': " << refused.body;
    EXPECT_EQ(refused.json().value("field", ""), "Idempotency-Key") << refused.body;
  }
  // A quoted key (a Structured Fields string) is the same key unquoted.
  auto quoted = post(c, "/api/v1/jobs", kJob, "\"retry-me\"");
  EXPECT_EQ(quoted.headers["idempotent-replayed"], "true") << quoted.body;
  EXPECT_EQ(total(c, "jobs"), 1);
  EXPECT_EQ(server.terminate(), 0);
}

// An import held open (VVT_TEST_HOLD_MS) while its retry arrives, then many retries at once: one
// experiment, and every retry gets the first answer or is told to wait (409, Retry-After). The
// in-flight answer itself is tested deterministically in tests/unit/server/idempotency_test.cpp.
TEST_F(IdempotencyTest, RetriesOfAnImportInFlightWaitThenReplayAndConcurrentRetriesCreateOne) {
  const std::string csv = synthetic_experiment_csv(11);
  ServerProcess server((dir_ / "c.db").string(), {{"VVT_TEST_HOLD_MS", "1500"}});
  auto first = std::async(std::launch::async, [&] {
    auto c = server.client();
    return post_csv(c, csv, "import-1");
  });
  auto c = server.client();
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < deadline &&
         c.get("/metrics").body.find("vvt_imports_in_progress 1") == std::string::npos) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  // The retry's claim waits for the store behind the held import, so it sees the first request
  // either still unanswered (409) or answered (the replay); never a second import.
  auto busy = post_csv(c, csv, "import-1");
  const auto created = first.get();
  ASSERT_EQ(created.status, 201) << created.body;
  if (busy.status == 409) {
    EXPECT_EQ(busy.headers["retry-after"], "1");
    EXPECT_EQ(busy.json().value("field", ""), "Idempotency-Key");
  } else {
    EXPECT_EQ(busy.status, 201) << busy.body;
    EXPECT_EQ(busy.headers["idempotent-replayed"], "true");
    EXPECT_EQ(busy.headers["location"], created.headers.at("location"));
  }
  auto replayed = post_csv(c, csv, "import-1");
  EXPECT_EQ(replayed.status, 201);
  EXPECT_EQ(replayed.headers["location"], created.headers.at("location"));
  EXPECT_EQ(replayed.headers["idempotent-replayed"], "true");
  EXPECT_EQ(total(c, "experiments"), 1);

  std::vector<std::future<client::HttpResponse>> retries;
  for (int i = 0; i < 6; ++i) {
    retries.push_back(std::async(std::launch::async, [&] {
      auto own = server.client();
      return post_csv(own, csv, "import-2");
    }));
  }
  std::set<std::string> locations;
  int fresh = 0;
  for (auto& f : retries) {
    const auto r = f.get();
    ASSERT_TRUE(r.status == 201 || r.status == 409) << r.status << " " << r.body;
    if (r.status == 201) {
      locations.insert(r.headers.at("location"));
      if (!r.headers.count("idempotent-replayed")) ++fresh;
    }
  }
  EXPECT_EQ(fresh, 1) << "exactly one of the concurrent retries ran";
  EXPECT_EQ(locations.size(), 1u);
  EXPECT_EQ(total(c, "experiments"), 2);
  EXPECT_EQ(server.terminate(), 0);
}

// The crash window: the server dies after a keyed POST created its resource but before the answer
// was stored. The claim, the resource and the answer are one transaction, so nothing of it
// survives, and the retry after the restart creates the resource once (it used to find the job
// created and the key still "in flight" for 5 minutes, then create a second one).
TEST_F(IdempotencyTest, ACrashBeforeTheAnswerIsStoredLeavesNothingAndTheRetryCreatesOne) {
  const std::string db = (dir_ / "crash.db").string();
  {
    ServerProcess server(db);
    auto c = server.client();
    ASSERT_EQ(c.post_csv("/api/v1/experiments", synthetic_experiment_csv(9)).status, 201);
    ASSERT_EQ(server.terminate(), 0);
  }
  {
    ServerProcess server(db, {{"VVT_TEST_CRASH_BEFORE_IDEMPOTENT_COMMIT", "1"}});
    auto c = server.client();
    int status = 0;
    try {
      status = post(c, "/api/v1/jobs", kJob, "crash-1").status;
    } catch (const std::exception&) {
      status = -1;  // the process ended before answering
    }
    EXPECT_EQ(status, -1);
    EXPECT_EQ(server.wait_exit(std::chrono::seconds(30)), 70);
  }
  ServerProcess server(db);
  auto c = server.client();
  EXPECT_EQ(total(c, "jobs"), 0) << "the job of the crashed request was committed";
  const auto retried = post(c, "/api/v1/jobs", kJob, "crash-1");
  ASSERT_EQ(retried.status, 202) << retried.body;
  EXPECT_EQ(retried.headers.count("idempotent-replayed"), 0u);
  const auto again = post(c, "/api/v1/jobs", kJob, "crash-1");
  EXPECT_EQ(again.status, 202);
  EXPECT_EQ(again.headers.at("idempotent-replayed"), "true");
  EXPECT_EQ(total(c, "jobs"), 1);
  EXPECT_EQ(server.terminate(), 0);
}

}  // namespace
}  // namespace vvt::integration
