// A failed job says why with a code a script can branch on (jobs.error_code, migration 0006), and
// a job that did not fail has none.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "experiment_fixture.hpp"
#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

TEST(JobErrorCode, AnInfeasibleDesignFailsWithItsCodeAndASucceededJobHasNone) {
  const auto dir = temp_dir();
  ServerProcess server((dir / "codes.db").string());
  auto c = server.client();
  const IdentifiedExample identified = identify_example(c);
  EXPECT_TRUE(identified.job["error_code"].is_null()) << identified.job.dump();
  const auto model_id = identified.model_id();

  // A variance bound far below what any controller achieves on this plant.
  auto design = c.post_json("/api/v1/jobs", {{"kind", "design"},
                                             {"model_id", model_id},
                                             {"params", {{"variant", "single"}, {"ybar", 1e-6}}}});
  ASSERT_EQ(design.status, 202) << design.body;
  const json failed = wait_for_job(c, design.json()["id"]);
  ASSERT_EQ(failed["status"], "failed") << failed.dump();
  EXPECT_EQ(failed["error_code"], "infeasible") << failed.dump();
  EXPECT_NE(failed["error"].get<std::string>().find("infeasible"), std::string::npos)
      << failed.dump();
  // The listing carries it too.
  const json listed = c.get("/api/v1/jobs?status=failed").json();
  ASSERT_EQ(listed["items"].size(), 1u) << listed.dump();
  EXPECT_EQ(listed["items"][0]["error_code"], "infeasible");
  ASSERT_EQ(server.terminate(), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vvt::integration
