// FamilyRepository's behaviour on both backends: names, membership and the nominal model.

#include <gtest/gtest.h>

#include <string>

#include "repository_set.hpp"

namespace vvt::server {
namespace {

using AddModel = FamilyRepository::AddModel;
using RemoveModel = FamilyRepository::RemoveModel;
using SetNominal = FamilyRepository::SetNominal;

class FamilyRepositoryTest : public RepositoryTest {
 protected:
  std::int64_t family_model(const std::string& name) {
    NewModel m;
    m.name = name;
    m.body = nlohmann::json::object();
    return all().models.insert(m);
  }
};

TEST_P(FamilyRepositoryTest, ANameIsTakenOnceAndTheListPagesById) {
  const auto a = all().families.create("cam A", "intake");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->description, "intake");
  EXPECT_FALSE(a->nominal_model_id);
  EXPECT_FALSE(all().families.create("cam A", "again"));
  const auto b = all().families.create("cam B", "");
  ASSERT_TRUE(b);
  const auto page = all().families.list(1, 1);
  EXPECT_EQ(page.total, 2);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, b->id);
  EXPECT_EQ(all().families.get(a->id)->name, "cam A");
  EXPECT_FALSE(all().families.get(b->id + 100));
  EXPECT_TRUE(all().families.exists(b->id));
}

TEST_P(FamilyRepositoryTest, AModelBelongsToOneFamilyAtMost) {
  const auto a = all().families.create("cam A", "");
  const auto b = all().families.create("cam B", "");
  ASSERT_TRUE(a && b);
  const auto m = family_model("m");
  EXPECT_EQ(all().families.add_model(a->id + b->id + 100, m).kind, AddModel::no_family);
  EXPECT_EQ(all().families.add_model(a->id, m + 100).kind, AddModel::no_model);
  EXPECT_EQ(all().families.add_model(a->id, m).kind, AddModel::added);
  EXPECT_EQ(all().models.get(m)->family_id, a->id);
  EXPECT_EQ(all().families.add_model(a->id, m).kind, AddModel::already_member);
  const auto other = all().families.add_model(b->id, m);
  EXPECT_EQ(other.kind, AddModel::in_other_family);
  EXPECT_EQ(other.other_family_id, a->id);
  EXPECT_EQ(all().models.get(m)->family_id, a->id);
}

TEST_P(FamilyRepositoryTest, TheNominalModelIsAMemberAndStaysOne) {
  const auto f = all().families.create("cam A", "");
  ASSERT_TRUE(f);
  const auto nominal = family_model("nominal");
  const auto outsider = family_model("outsider");
  ASSERT_EQ(all().families.add_model(f->id, nominal).kind, AddModel::added);
  EXPECT_EQ(all().families.set_nominal(f->id, outsider), SetNominal::not_member);
  EXPECT_EQ(all().families.set_nominal(f->id + 100, nominal), SetNominal::no_family);
  EXPECT_EQ(all().families.set_nominal(f->id, nominal), SetNominal::set);
  EXPECT_EQ(all().families.get(f->id)->nominal_model_id, nominal);
  EXPECT_EQ(all().families.remove_model(f->id, nominal), RemoveModel::is_nominal);
  EXPECT_EQ(all().families.remove_model(f->id, outsider), RemoveModel::not_member);
  EXPECT_EQ(all().families.remove_model(f->id + 100, nominal), RemoveModel::no_family);
  EXPECT_EQ(all().models.get(nominal)->family_id, f->id);
}

TEST_P(FamilyRepositoryTest, AFamilyWithModelsIsInUseUntilTheyLeave) {
  const auto f = all().families.create("cam A", "");
  ASSERT_TRUE(f);
  const auto m = family_model("m");
  ASSERT_EQ(all().families.add_model(f->id, m).kind, AddModel::added);
  EXPECT_EQ(all().families.remove(f->id), FamilyRepository::Remove::in_use);
  EXPECT_EQ(all().families.remove_model(f->id, m), RemoveModel::removed);
  EXPECT_FALSE(all().models.get(m)->family_id);
  EXPECT_EQ(all().families.remove(f->id), FamilyRepository::Remove::removed);
  EXPECT_EQ(all().families.remove(f->id), FamilyRepository::Remove::not_found);
  EXPECT_TRUE(all().models.exists(m));
}

INSTANTIATE_TEST_SUITE_P(Backends, FamilyRepositoryTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
