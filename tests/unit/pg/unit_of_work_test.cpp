// UnitOfWork on both backends: calls of several repositories inside one commit together or not
// at all.

#include <gtest/gtest.h>

#include <stdexcept>

#include "both_backends.hpp"
#include "job_repository.hpp"
#include "pg/pg_job_repository.hpp"
#include "pg/pg_token_repository.hpp"
#include "pg/pg_unit_of_work.hpp"
#include "token_repository.hpp"
#include "unit_of_work.hpp"

namespace vvt::server {
namespace {

struct TwoRepositories {
  std::unique_ptr<UnitOfWork> transaction;
  std::unique_ptr<TokenRepository> tokens;
  std::unique_ptr<JobRepository> jobs;
};

class UnitOfWorkTest : public BothBackends<TwoRepositories> {
 protected:
  UnitOfWorkTest()
      : BothBackends(
            [](Store& s) {
              return std::make_unique<TwoRepositories>(
                  TwoRepositories{make_sqlite_unit_of_work(s), make_sqlite_token_repository(s),
                                  make_sqlite_job_repository(s)});
            },
            [](pg::PgPool& p) {
              return std::make_unique<TwoRepositories>(
                  TwoRepositories{pg::make_pg_unit_of_work(p), pg::make_pg_token_repository(p),
                                  pg::make_pg_job_repository(p)});
            }) {}
};

TEST_P(UnitOfWorkTest, SeveralRepositoriesCommitTogetherOrNotAtAll) {
  auto& r = *repo;
  EXPECT_THROW((*r.transaction)([&] {
                 r.tokens->create("t", "viewer", "h-rolled-back");
                 r.jobs->create(nlohmann::json{{"kind", "analyze"}}, std::nullopt);
                 throw std::runtime_error("the caller's check failed");
               }),
               std::runtime_error);
  EXPECT_EQ(r.tokens->list(10, 0).total, 0) << "the token of a rolled-back unit stayed";
  EXPECT_EQ(r.jobs->list(std::nullopt, std::nullopt, 10, 0).total, 0);

  const auto id = (*r.transaction)([&] {
    r.tokens->create("t", "viewer", "h-kept");
    // Inside the unit, a read sees what the unit wrote.
    EXPECT_TRUE(r.tokens->active_by_hash("h-kept"));
    return r.jobs->create(nlohmann::json{{"kind", "analyze"}}, std::nullopt).id;
  });
  EXPECT_TRUE(r.tokens->active_by_hash("h-kept"));
  EXPECT_TRUE(r.jobs->get(id));
}

INSTANTIATE_TEST_SUITE_P(Backends, UnitOfWorkTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
