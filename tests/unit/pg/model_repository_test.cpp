// ModelRepository's behaviour on both backends (repository_set.hpp).

#include <gtest/gtest.h>

#include <string>

#include "repository_set.hpp"

namespace vvt::server {
namespace {

NewModel model_at(const std::string& name, std::optional<double> rpm, std::optional<double> oil,
                  std::optional<std::int64_t> family = std::nullopt) {
  NewModel m;
  m.name = name;
  m.rpm = rpm;
  m.oil_psi = oil;
  m.family_id = family;
  m.body = {{"plant", {{"a", 0.9}}}};
  return m;
}

class ModelRepositoryTest : public RepositoryTest {};

TEST_P(ModelRepositoryTest, TheBodyIsStoredWithoutTheRowsMembers) {
  NewModel m = model_at("entered", 1500.0, 60.0);
  m.oil_temp_c = 90.0;
  m.body = {{"id", 7}, {"name", "x"}, {"operating_point", {{"rpm", 1}}}, {"plant", {{"a", 0.5}}}};
  const auto id = all().models.insert(m);
  const auto got = all().models.get(id);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->name, "entered");
  EXPECT_EQ(got->kind, "open");
  EXPECT_EQ(got->source, "entered");
  EXPECT_EQ(got->rpm, 1500.0);
  EXPECT_EQ(got->oil_temp_c, 90.0);
  EXPECT_FALSE(got->experiment_id);
  EXPECT_FALSE(got->job_id);
  EXPECT_EQ(nlohmann::json::parse(got->body), (nlohmann::json{{"plant", {{"a", 0.5}}}}));
  EXPECT_FALSE(all().models.get(id + 100));
  EXPECT_TRUE(all().models.exists(id));
  NewModel bad = model_at("closed?", 1.0, 1.0);
  bad.kind = "half-open";  // the schema's CHECK
  EXPECT_ANY_THROW(all().models.insert(bad));
  EXPECT_EQ(all().models.list(std::nullopt, std::nullopt, 10, 0).total, 1);
}

TEST_P(ModelRepositoryTest, AFamilysModelsComeByRpmThenOilPressureWithUnknownsFirst) {
  const auto family = all().families.create("cam A", "");
  ASSERT_TRUE(family);
  const auto high = all().models.insert(model_at("high", 3000.0, 40.0, family->id));
  const auto low_rich = all().models.insert(model_at("low rich", 1000.0, 80.0, family->id));
  const auto low_lean = all().models.insert(model_at("low lean", 1000.0, 30.0, family->id));
  const auto unknown = all().models.insert(model_at("unknown", std::nullopt, 50.0, family->id));
  const auto low_unknown = all().models.insert(model_at("low ?", 1000.0, std::nullopt, family->id));
  all().models.insert(model_at("elsewhere", 500.0, 50.0));
  const auto members = all().models.in_family(family->id, false);
  ASSERT_EQ(members.size(), 5u);
  const std::int64_t expected[] = {unknown, low_unknown, low_lean, low_rich, high};
  for (size_t i = 0; i < members.size(); ++i) {
    EXPECT_EQ(members[i].id, expected[i]) << "at " << i << ": " << members[i].name;
    EXPECT_EQ(members[i].body, "") << "the body was read without being asked for";
  }
  const auto with_body = all().models.in_family(family->id, true);
  ASSERT_EQ(with_body.size(), 5u);
  EXPECT_FALSE(with_body[0].body.empty());
}

TEST_P(ModelRepositoryTest, ListFiltersByFamilyAndExperimentInPages) {
  const auto family = all().families.create("cam B", "");
  ASSERT_TRUE(family);
  const auto a = all().models.insert(model_at("a", 1.0, 1.0, family->id));
  all().models.insert(model_at("b", 1.0, 1.0));
  const auto c = all().models.insert(model_at("c", 1.0, 1.0, family->id));
  EXPECT_EQ(all().models.list(std::nullopt, std::nullopt, 10, 0).total, 3);
  const auto in_family = all().models.list(family->id, std::nullopt, 1, 1);
  EXPECT_EQ(in_family.total, 2);
  ASSERT_EQ(in_family.items.size(), 1u);
  EXPECT_EQ(in_family.items[0].id, c);
  EXPECT_EQ(all().models.list(family->id, std::nullopt, 1, 0).items.at(0).id, a);
  EXPECT_EQ(all().models.list(std::nullopt, 12345, 10, 0).total, 0);
}

TEST_P(ModelRepositoryTest, ANominalModelOrOneWithControllersIsInUseAndTheTransactionGoesOn) {
  const auto family = all().families.create("cam C", "");
  ASSERT_TRUE(family);
  const auto nominal = all().models.insert(model_at("nominal", 1.0, 1.0, family->id));
  ASSERT_EQ(all().families.set_nominal(family->id, nominal), FamilyRepository::SetNominal::set);
  const auto designed_for = all().models.insert(model_at("designed for", 1.0, 1.0));
  NewController k;
  k.name = "pi";
  k.kind = "pi";
  k.model_id = designed_for;
  k.body = nlohmann::json::object();
  all().controllers.insert(k);
  const auto spare = all().models.insert(model_at("spare", 1.0, 1.0));
  // A refusal inside a unit of work does not spoil it (on PostgreSQL a failed statement would
  // abort the transaction): the insert after it commits.
  std::int64_t after = 0;
  all().transaction([&] {
    EXPECT_EQ(all().models.remove(nominal), ModelRepository::Remove::in_use);
    EXPECT_EQ(all().models.remove(designed_for), ModelRepository::Remove::in_use);
    after = all().models.insert(model_at("after", 1.0, 1.0));
  });
  EXPECT_TRUE(all().models.exists(after));
  EXPECT_TRUE(all().models.exists(nominal));
  EXPECT_EQ(all().models.remove(spare), ModelRepository::Remove::removed);
  EXPECT_EQ(all().models.remove(spare), ModelRepository::Remove::not_found);
}

INSTANTIATE_TEST_SUITE_P(Backends, ModelRepositoryTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
