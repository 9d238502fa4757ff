// TokenRepository's behaviour, the same tests against both backends (both_backends.hpp).

#include <gtest/gtest.h>

#include <string>

#include "both_backends.hpp"
#include "pg/pg_token_repository.hpp"
#include "token_repository.hpp"

namespace vvt::server {
namespace {

class TokenRepositoryTest : public BothBackends<TokenRepository> {
 protected:
  TokenRepositoryTest()
      : BothBackends(make_sqlite_token_repository, pg::make_pg_token_repository) {}
};

TEST_P(TokenRepositoryTest, CreateListAndGet) {
  const auto a = repo->create("ci", "operator", std::string(64, 'a'));
  const auto b = repo->create("dashboard", "viewer", std::string(64, 'b'));
  EXPECT_GT(a.id, 0);
  EXPECT_LT(a.id, b.id);
  EXPECT_EQ(a.name, "ci");
  EXPECT_EQ(a.role, "operator");
  EXPECT_FALSE(a.created_at.empty());
  EXPECT_EQ(a.revoked_at, std::nullopt);
  const auto got = repo->get(b.id);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->name, "dashboard");
  EXPECT_EQ(got->created_at, b.created_at);
  EXPECT_FALSE(repo->get(b.id + 100));
  auto page = repo->list(1, 1);
  EXPECT_EQ(page.total, 2);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, b.id);
}

TEST_P(TokenRepositoryTest, TheSchemaRefusesADuplicateHashAndAnUnknownRole) {
  repo->create("one", "admin", "h1");
  EXPECT_ANY_THROW(repo->create("two", "admin", "h1"));
  EXPECT_ANY_THROW(repo->create("three", "root", "h3"));
  EXPECT_EQ(repo->list(10, 0).total, 1) << "a refused token was stored";
}

TEST_P(TokenRepositoryTest, ARevokedTokenNoLongerAuthenticates) {
  const auto t = repo->create("ci", "operator", "hash-ci");
  const auto found = repo->active_by_hash("hash-ci");
  ASSERT_TRUE(found);
  EXPECT_EQ(found->id, t.id);
  EXPECT_FALSE(repo->active_by_hash("hash-other"));
  EXPECT_EQ(repo->revoke(t.id), TokenRepository::Revoke::revoked);
  EXPECT_FALSE(repo->active_by_hash("hash-ci")) << "a revoked token still authenticates";
  EXPECT_TRUE(repo->get(t.id)->revoked_at);
  EXPECT_EQ(repo->revoke(t.id), TokenRepository::Revoke::already_revoked);
  EXPECT_EQ(repo->revoke(t.id + 100), TokenRepository::Revoke::not_found);
}

INSTANTIATE_TEST_SUITE_P(Backends, TokenRepositoryTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
