// CampaignRepository's behaviour on both backends (repository_set.hpp).

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

#include "repository_set.hpp"

namespace vvt::server {
namespace {

using nlohmann::json;

class CampaignRepositoryTest : public RepositoryTest {};

TEST_P(CampaignRepositoryTest, CreateGetAndListNewestFirstWithoutSteps) {
  const auto a = all().campaigns.create("sweep", json{{"rpm", {1000, 2000}}});
  const auto b = all().campaigns.create("second", json::object());
  const auto got = all().campaigns.get(a);
  ASSERT_TRUE(got);
  EXPECT_EQ(got->at("id"), a);
  EXPECT_EQ(got->at("name"), "sweep");
  EXPECT_EQ(got->at("config"), (json{{"rpm", {1000, 2000}}}));
  EXPECT_EQ(got->at("steps"), json::object());
  EXPECT_EQ(got->at("has_report"), false);
  EXPECT_TRUE(got->at("report_job_id").is_null());
  EXPECT_FALSE(got->at("created_at").get<std::string>().empty());
  EXPECT_FALSE(all().campaigns.get(b + 100));
  const auto page = all().campaigns.list(1, 0);
  EXPECT_EQ(page.at("total"), 2);
  ASSERT_EQ(page.at("items").size(), 1u);
  EXPECT_EQ(page.at("items")[0].at("id"), b);
  EXPECT_FALSE(page.at("items")[0].contains("steps"));
  EXPECT_EQ(all().campaigns.list(1, 1).at("items")[0].at("id"), a);
}

TEST_P(CampaignRepositoryTest, StepsAreSetByKeyAndStepsPutAtOnceAreAllKept) {
  const auto id = all().campaigns.create("sweep", json::object());
  EXPECT_TRUE(all().campaigns.put_step(id, "identify:1000", "running", nullptr));
  EXPECT_TRUE(all().campaigns.put_step(id, "identify:1000", "done", json{{"model_id", 3}}));
  EXPECT_FALSE(all().campaigns.put_step(id + 100, "x", "done", nullptr));
  // Read-modify-write of one steps object from several threads (connections): none is lost.
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 5; ++i) {
        std::string key = "design:";
        key += std::to_string(t * 10 + i);
        all().campaigns.put_step(id, key, "done", nullptr);
      }
    });
  }
  for (auto& th : threads) th.join();
  const auto steps = all().campaigns.get(id)->at("steps");
  EXPECT_EQ(steps.size(), 21u) << steps.dump();
  EXPECT_EQ(steps.at("identify:1000").at("status"), "done");
  EXPECT_EQ(steps.at("identify:1000").at("result").at("model_id"), 3);
  EXPECT_TRUE(steps.at("identify:1000").contains("updated_at"));
}

TEST_P(CampaignRepositoryTest, TheReportAppearsWhenItsJobStoresIt) {
  const auto id = all().campaigns.create("sweep", json::object());
  EXPECT_FALSE(all().campaigns.report(id));
  const auto job = all().jobs.create(json{{"kind", "compare"}}, std::nullopt);
  all().campaigns.store_report(id, job.id, json{{"best", 2}});
  EXPECT_EQ(all().campaigns.report(id), (json{{"best", 2}}));
  const auto got = all().campaigns.get(id);
  EXPECT_EQ(got->at("has_report"), true);
  EXPECT_EQ(got->at("report_job_id"), job.id);
  EXPECT_FALSE(all().campaigns.report(id + 100));
}

INSTANTIATE_TEST_SUITE_P(Backends, CampaignRepositoryTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
