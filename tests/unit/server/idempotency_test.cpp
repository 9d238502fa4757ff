// respond_idempotently on the SQLite repository (a real database file): the outcomes that depend
// on timing in a running server (a retry while the first request runs, a claim left by a dead
// server, expiry) made deterministic by calling it directly with chosen clocks.

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "idempotency.hpp"
#include "idempotency_repository.hpp"
#include "problem.hpp"
#include "server_test_support.hpp"

namespace vvt::server::testing {
namespace {

using Claim = IdempotencyRepository::Claim;

class IdempotencyUnitTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir();
    store_ = std::make_unique<Store>((dir_ / "keys.db").string());
    repo_ = make_sqlite_idempotency_repository(*store_);
    route_.method = "POST";
    route_.pattern = "/api/v1/jobs";
    principal_.role = Role::operator_;
    principal_.token_id = 4;
  }
  void TearDown() override {
    repo_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }

  Response call(const std::string& key, const std::string& body,
                const std::function<Response()>& run) {
    const Request r =
        make_request("POST", "/api/v1/jobs", body,
                     {{"content-type", "application/json"}, {"idempotency-key", key}});
    return respond_idempotently(*repo_, IdempotencyPolicy{}, r, route_, principal_, run);
  }
  static Response created(const std::string& body) {
    Response r;
    r.status = 202;
    r.body = body;
    r.headers.emplace_back("Location", "/api/v1/jobs/1");
    return r;
  }

  std::filesystem::path dir_;
  std::unique_ptr<Store> store_;
  std::unique_ptr<IdempotencyRepository> repo_;
  Route route_;
  Principal principal_;
};

TEST_F(IdempotencyUnitTest, ARetryWhileTheFirstRunsIsTold409WithRetryAfterAndRunsNothing) {
  int runs = 0;
  Response first = call("k1", "{}", [&]() -> Response {
    ++runs;
    // The retry arrives while the first request is still in its handler.
    try {
      call("k1", "{}", [&] {
        ++runs;
        return created("second");
      });
      ADD_FAILURE() << "the retry ran or was answered";
    } catch (const Problem& p) {
      EXPECT_EQ(p.status(), 409);
      EXPECT_EQ(p.field(), "Idempotency-Key");
      EXPECT_EQ(p.headers.size(), 1u);
      if (!p.headers.empty()) {
        EXPECT_EQ(p.headers[0].first, "Retry-After");
      }
    }
    return created("first");
  });
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(first.body, "first");
  const Response replay = call("k1", "{}", [&] {
    ++runs;
    return created("third");
  });
  EXPECT_EQ(runs, 1);
  EXPECT_EQ(replay.status, 202);
  EXPECT_EQ(replay.body, "first");
  ASSERT_EQ(replay.headers.size(), 2u);
  EXPECT_EQ(replay.headers[0], (std::pair<std::string, std::string>{"Location", "/api/v1/jobs/1"}));
  EXPECT_EQ(replay.headers[1].first, "Idempotent-Replayed");
}

TEST_F(IdempotencyUnitTest, ErrorsAndExceptionsReleaseTheKey) {
  Response refused = call("k2", "{}", [] {
    Response r;
    r.status = 422;
    return r;
  });
  EXPECT_EQ(refused.status, 422);
  EXPECT_THROW(call("k2", "{}", []() -> Response { throw std::runtime_error("store failed"); }),
               std::runtime_error);
  int runs = 0;
  const Response ok = call("k2", "{\"fixed\":1}", [&] {
    ++runs;
    return created("ok");
  });
  EXPECT_EQ(runs, 1) << "a key whose requests failed is free for a corrected one";
  EXPECT_EQ(ok.status, 202);
  EXPECT_THROW(call("k2", "{}", [] { return created("other"); }), Problem);  // now it is bound
}

TEST_F(IdempotencyUnitTest, ClaimsGoStaleAndRecordsExpireOnTheirClocks) {
  const std::string scope = "token:4 POST /api/v1/jobs";
  EXPECT_EQ(repo_->claim(scope, "k3", "f", 1000, 86400, 300).claim, Claim::claimed);
  EXPECT_EQ(repo_->claim(scope, "k3", "f", 1299, 86400, 300).claim, Claim::in_flight);
  // Its server died: after stale_s the key may be claimed again.
  EXPECT_EQ(repo_->claim(scope, "k3", "f", 1301, 86400, 300).claim, Claim::claimed);
  Response r = created("done");
  repo_->complete(scope, "k3", r);
  const auto replay = repo_->claim(scope, "k3", "f", 1301 + 86399, 86400, 300);
  EXPECT_EQ(replay.claim, Claim::replay);
  ASSERT_TRUE(replay.response);
  EXPECT_EQ(replay.response->body, "done");
  EXPECT_EQ(repo_->claim(scope, "k3", "g", 1301 + 86399, 86400, 300).claim, Claim::mismatch);
  // After expiry_s the record is gone and the key is new again.
  EXPECT_EQ(repo_->claim(scope, "k3", "g", 1302 + 86400, 86400, 300).claim, Claim::claimed);
  // Other scopes never see each other's keys.
  EXPECT_EQ(repo_->claim("admin POST /api/v1/jobs", "k3", "f", 1302 + 86400, 86400, 300).claim,
            Claim::claimed);
}

}  // namespace
}  // namespace vvt::server::testing
