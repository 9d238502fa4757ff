// ControllerRepository's behaviour on both backends (repository_set.hpp).

#include <gtest/gtest.h>

#include <string>

#include "repository_set.hpp"

namespace vvt::server {
namespace {

class ControllerRepositoryTest : public RepositoryTest {
 protected:
  std::int64_t controller_for(std::optional<std::int64_t> model, const std::string& name) {
    NewController c;
    c.name = name;
    c.kind = "pi";
    c.model_id = model;
    c.body = {{"kp", 0.1}, {"ki", 2.0}};
    return all().controllers.insert(c);
  }
  std::int64_t controller_model() {
    NewModel m;
    m.name = "plant";
    m.body = nlohmann::json::object();
    return all().models.insert(m);
  }
};

TEST_P(ControllerRepositoryTest, InsertGetAndListByModelInPages) {
  const auto model = controller_model();
  const auto a = controller_for(model, "a");
  const auto b = controller_for(std::nullopt, "b");
  const auto c = controller_for(model, "c");
  const auto got = all().controllers.get(a);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->name, "a");
  EXPECT_EQ(got->kind, "pi");
  EXPECT_EQ(got->source, "entered");
  EXPECT_EQ(got->model_id, model);
  EXPECT_FALSE(got->job_id);
  EXPECT_EQ(nlohmann::json::parse(got->body), (nlohmann::json{{"kp", 0.1}, {"ki", 2.0}}));
  EXPECT_FALSE(all().controllers.get(c + 100));
  EXPECT_TRUE(all().controllers.exists(b));
  EXPECT_EQ(all().controllers.list(std::nullopt, 10, 0).total, 3);
  const auto page = all().controllers.list(model, 1, 1);
  EXPECT_EQ(page.total, 2);
  ASSERT_EQ(page.items.size(), 1u);
  EXPECT_EQ(page.items[0].id, c);
}

TEST_P(ControllerRepositoryTest, TheSchemaRefusesAnUnknownSourceOrModel) {
  NewController c;
  c.name = "x";
  c.kind = "pi";
  c.source = "dreamed";
  c.body = nlohmann::json::object();
  EXPECT_ANY_THROW(all().controllers.insert(c));
  c.source = "entered";
  c.model_id = 4242;
  EXPECT_ANY_THROW(all().controllers.insert(c));
  EXPECT_EQ(all().controllers.list(std::nullopt, 10, 0).total, 0);
}

TEST_P(ControllerRepositoryTest, ADeployedControllerIsInUse) {
  const auto deployed = controller_for(std::nullopt, "deployed");
  const auto spare = controller_for(std::nullopt, "spare");
  NewBench b;
  b.name = "cell";
  b.agent_token_hash = "h";
  const auto bench = all().benches.create(b);
  ASSERT_TRUE(bench);
  all().agents.create_deployment(deployed, bench->id, nlohmann::json::object());
  EXPECT_EQ(all().controllers.remove(deployed), ControllerRepository::Remove::in_use);
  EXPECT_TRUE(all().controllers.exists(deployed));
  EXPECT_EQ(all().controllers.remove(spare), ControllerRepository::Remove::removed);
  EXPECT_EQ(all().controllers.remove(spare), ControllerRepository::Remove::not_found);
}

INSTANTIATE_TEST_SUITE_P(Backends, ControllerRepositoryTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
