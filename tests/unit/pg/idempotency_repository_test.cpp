// IdempotencyRepository's behaviour on both backends: claims, their expiry and staleness, one
// winner among concurrent claims (on PostgreSQL: connections as separate replicas would hold),
// and atomically()'s all-or-nothing.

#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "repository_set.hpp"

namespace vvt::server {
namespace {

using Claim = IdempotencyRepository::Claim;

class IdempotencyRepositoryTest : public RepositoryTest {
 protected:
  const std::string scope_ = "operator POST /api/v1/jobs";
};

TEST_P(IdempotencyRepositoryTest, ClaimsGoStaleAndRecordsExpireOnTheirClocks) {
  auto& keys = all().idempotency;
  EXPECT_EQ(keys.claim(scope_, "k3", "f", 1000, 86400, 300).claim, Claim::claimed);
  EXPECT_EQ(keys.claim(scope_, "k3", "f", 1299, 86400, 300).claim, Claim::in_flight);
  // Its server died: after stale_s the key may be claimed again.
  EXPECT_EQ(keys.claim(scope_, "k3", "f", 1301, 86400, 300).claim, Claim::claimed);
  Response r;
  r.status = 201;
  r.content_type = "application/json";
  r.headers.emplace_back("Location", "/api/v1/jobs/7");
  r.body = R"({"id":7})";
  keys.complete(scope_, "k3", r);
  const auto replay = keys.claim(scope_, "k3", "f", 1301 + 86399, 86400, 300);
  EXPECT_EQ(replay.claim, Claim::replay);
  ASSERT_TRUE(replay.response);
  EXPECT_EQ(replay.response->status, 201);
  EXPECT_EQ(replay.response->body, r.body);
  EXPECT_EQ(replay.response->content_type, "application/json");
  ASSERT_EQ(replay.response->headers.size(), 1u);
  EXPECT_EQ(replay.response->headers[0].second, "/api/v1/jobs/7");
  EXPECT_EQ(keys.claim(scope_, "k3", "g", 1301 + 86399, 86400, 300).claim, Claim::mismatch);
  // Expired: a new request with the key.
  EXPECT_EQ(keys.claim(scope_, "k3", "g", 1302 + 86400, 86400, 300).claim, Claim::claimed);
  // Keys are per scope (the caller and route).
  EXPECT_EQ(keys.claim("admin POST /api/v1/jobs", "k3", "f", 1302 + 86400, 86400, 300).claim,
            Claim::claimed);
}

TEST_P(IdempotencyRepositoryTest, OfClaimsAtOnceExactlyOneRunsTheRequest) {
  for (int round = 0; round < 5; ++round) {
    std::string key = "race-";
    key += std::to_string(round);
    std::atomic<int> claimed{0}, in_flight{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) {
      threads.emplace_back([&] {
        const auto c = all().idempotency.claim(scope_, key, "f", 5000, 86400, 300).claim;
        if (c == Claim::claimed) ++claimed;
        if (c == Claim::in_flight) ++in_flight;
      });
    }
    for (auto& th : threads) th.join();
    EXPECT_EQ(claimed.load(), 1) << key;
    EXPECT_EQ(in_flight.load(), 3) << key;
  }
}

TEST_P(IdempotencyRepositoryTest, AtomicallyKeepsWhatItWroteOnlyWhenTold) {
  const auto run = [&](const std::string& name, bool commit_it) {
    return all().idempotency.atomically([&](bool& commit) {
      std::string hash = "hash-";
      hash += name;
      all().tokens.create(name, "viewer", hash);
      all().idempotency.claim(scope_, name, "f", 100, 86400, 300);
      commit = commit_it;
      Response r;
      r.status = commit_it ? 201 : 422;
      return r;
    });
  };
  EXPECT_EQ(run("dropped", false).status, 422);
  EXPECT_EQ(all().tokens.list(10, 0).total, 0) << "written although not committed";
  EXPECT_EQ(all().idempotency.claim(scope_, "dropped", "f", 101, 86400, 300).claim, Claim::claimed)
      << "the claim inside survived the rollback";
  EXPECT_EQ(run("kept", true).status, 201);
  EXPECT_TRUE(all().tokens.active_by_hash("hash-kept"));
  EXPECT_EQ(all().idempotency.claim(scope_, "kept", "f", 101, 86400, 300).claim, Claim::in_flight);
  EXPECT_THROW(all().idempotency.atomically([&](bool& commit) -> Response {
    all().tokens.create("thrown", "viewer", "hash-thrown");
    commit = true;
    throw std::runtime_error("the handler failed");
  }),
               std::runtime_error);
  EXPECT_FALSE(all().tokens.active_by_hash("hash-thrown"));
}

INSTANTIATE_TEST_SUITE_P(Backends, IdempotencyRepositoryTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
