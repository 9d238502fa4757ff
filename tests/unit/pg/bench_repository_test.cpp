// BenchRepository's behaviour on both backends (repository_set.hpp).

#include <gtest/gtest.h>

#include <string>

#include "repository_set.hpp"

namespace vvt::server {
namespace {

NewBench bench_named(const std::string& name, const std::string& hash) {
  NewBench b;
  b.name = name;
  b.description = "cell ";
  b.description += name;
  b.driver = "sim";
  b.operating_point = {{"rpm", 1500.0}, {"oil_psi", 60.0}};
  b.agent_token_hash = hash;
  return b;
}

class BenchRepositoryTest : public RepositoryTest {};

TEST_P(BenchRepositoryTest, CreateRefusesATakenNameAndListsInIdOrderByPages) {
  auto& benches = all().benches;
  const auto a = benches.create(bench_named("cell-a", "ha"));
  ASSERT_TRUE(a);
  EXPECT_EQ(a->name, "cell-a");
  EXPECT_EQ(a->description, "cell cell-a");
  EXPECT_EQ(a->status, "offline");
  EXPECT_EQ(a->operating_point.at("rpm"), 1500.0);
  EXPECT_FALSE(a->last_seen_at);
  EXPECT_FALSE(a->created_at.empty());
  EXPECT_FALSE(benches.create(bench_named("cell-a", "hx"))) << "a second bench of one name";
  const auto b = benches.create(bench_named("cell-b", "hb"));
  ASSERT_TRUE(b);
  EXPECT_LT(a->id, b->id);
  const auto page = benches.list(1, 1);
  EXPECT_EQ(page.total, 2);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, b->id);
  EXPECT_EQ(benches.list(10, 2).items.size(), 0u);
  EXPECT_TRUE(benches.exists(a->id));
  EXPECT_FALSE(benches.exists(b->id + 100));
  EXPECT_FALSE(benches.get(b->id + 100));
  EXPECT_EQ(benches.get(a->id)->operating_point, a->operating_point);
}

TEST_P(BenchRepositoryTest, AnAgentTokenHashInUseIsAConstraintErrorAndNothingIsStored) {
  auto& benches = all().benches;
  ASSERT_TRUE(benches.create(bench_named("one", "same-hash")));
  EXPECT_ANY_THROW(benches.create(bench_named("two", "same-hash")));
  EXPECT_ANY_THROW(benches.create([] {
    auto b = bench_named("three", "h3");
    b.driver = "telepathy";  // the schema's CHECK
    return b;
  }()));
  EXPECT_EQ(benches.list(10, 0).total, 1);
}

TEST_P(BenchRepositoryTest, ANewAgentTokenReplacesTheOldOne) {
  auto& benches = all().benches;
  const auto b = benches.create(bench_named("cell", "old"));
  ASSERT_TRUE(b);
  const auto updated = benches.set_agent_token_hash(b->id, "new");
  ASSERT_TRUE(updated);
  EXPECT_EQ(updated->id, b->id);
  EXPECT_FALSE(all().agents.bench_by_token_hash("old")) << "the old token still identifies it";
  const auto identity = all().agents.bench_by_token_hash("new");
  ASSERT_TRUE(identity);
  EXPECT_EQ(identity->id, b->id);
  EXPECT_EQ(identity->name, "cell");
  EXPECT_FALSE(benches.set_agent_token_hash(b->id + 100, "other"));
}

TEST_P(BenchRepositoryTest, ABenchWithExperimentsOrDeploymentsIsInUse) {
  auto& benches = all().benches;
  const auto used = benches.create(bench_named("used", "hu"));
  const auto spare = benches.create(bench_named("spare", "hs"));
  ASSERT_TRUE(used && spare);
  NewBenchExperiment e;
  e.bench_id = used->id;
  e.kind = "prbs";
  e.name = "run";
  e.metadata = nlohmann::json::object();
  e.config = nlohmann::json::object();
  ASSERT_TRUE(all().agents.create_bench_experiment(e));
  EXPECT_EQ(benches.remove(used->id), BenchRepository::Remove::in_use);
  EXPECT_TRUE(benches.exists(used->id));
  EXPECT_EQ(benches.remove(spare->id), BenchRepository::Remove::removed);
  EXPECT_FALSE(benches.exists(spare->id));
  EXPECT_EQ(benches.remove(spare->id), BenchRepository::Remove::not_found);
}

INSTANTIATE_TEST_SUITE_P(Backends, BenchRepositoryTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
