// The whole loop on a real server: import the example CSV -> identify job -> model in a family ->
// design job (dual-input OCC) -> controller -> analyze job -> metrics; each result equal to the
// offline vvtctl command on the same input (same code path, so equal to the last bit). On both
// storage backends (test_database.hpp).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "experiment_fixture.hpp"
#include "server_process.hpp"
#include "test_database.hpp"
#include "test_paths.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

// The members of `offline` must be present and equal in `online` (which adds id, name, ...).
void expect_contains(const json& online, const json& offline, const std::string& what) {
  ASSERT_TRUE(offline.is_object()) << what << ": " << offline.dump();
  for (auto it = offline.begin(); it != offline.end(); ++it) {
    ASSERT_TRUE(online.contains(it.key())) << what << ": missing " << it.key();
    EXPECT_EQ(online[it.key()], it.value()) << what << ": " << it.key() << " differs";
  }
}

json run_vvtctl_json(const std::string& args) {
  const auto [code, out] = run_command(std::string(VVTCTL_PATH) + " " + args);
  EXPECT_EQ(code, 0) << "vvtctl " << args << "\n" << out;
  auto j = json::parse(out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << "vvtctl " << args << " printed no JSON:\n" << out;
  return j;
}

class Pipeline : public ::testing::TestWithParam<DbBackend> {};

TEST_P(Pipeline, ImportIdentifyDesignAnalyzeMatchesOfflineVvtctl) {
  if (!std::filesystem::exists(kExampleCsvPath)) GTEST_SKIP() << "missing " << kExampleCsvPath;
  const auto dir = temp_dir();
  std::string why_not;
  const auto db = test_database(GetParam(), dir, "pipeline", &why_not);
  if (db.empty()) {
    std::filesystem::remove_all(dir);
    GTEST_SKIP() << "PostgreSQL not available: " << why_not;
  }
  ServerProcess server(db, {}, {"--workers", "2"});
  auto c = server.client();

  // Import.
  auto imported = c.post_csv("/api/v1/experiments?name=example", read_file(kExampleCsvPath));
  ASSERT_EQ(imported.status, 201) << imported.body;
  const json experiment = imported.json();
  const int experiment_id = experiment["id"];
  EXPECT_EQ(experiment["operating_point"]["rpm"], 1500.0);

  // Identify into a family.
  auto family = c.post_json("/api/v1/families", {{"name", "example phaser"}});
  ASSERT_EQ(family.status, 201);
  const int family_id = family.json()["id"];
  const json identify_params = {{"markov", 40}, {"order", 4}};
  auto submitted = c.post_json("/api/v1/jobs", {{"kind", "identify"},
                                                {"experiment_id", experiment_id},
                                                {"family_id", family_id},
                                                {"params", identify_params}});
  ASSERT_EQ(submitted.status, 202) << submitted.body;
  EXPECT_EQ(submitted.json()["status"], "queued");
  json job = wait_for_job(c, submitted.json()["id"]);
  ASSERT_EQ(job["status"], "succeeded") << job.dump();
  EXPECT_EQ(job["progress"], 1.0);
  EXPECT_TRUE(job["error"].is_null());
  const int model_id = job["result"]["model_id"];
  const json model = c.get("/api/v1/models/" + std::to_string(model_id)).json();
  EXPECT_EQ(model["id"], model_id);
  EXPECT_EQ(model["family_id"], family_id);
  EXPECT_EQ(model["experiment_id"], experiment_id);
  EXPECT_EQ(model["operating_point"]["rpm"], 1500.0);
  const json offline_model =
      run_vvtctl_json("identify " + kExampleCsvPath + " --markov 40 --order 4");
  expect_contains(model, offline_model, "identified model");
  auto fam = c.get("/api/v1/families/" + std::to_string(family_id)).json();
  ASSERT_EQ(fam["models"].size(), 1u);
  EXPECT_EQ(fam["models"][0]["id"], model_id);
  ASSERT_EQ(c.put_json("/api/v1/families/" + std::to_string(family_id) + "/nominal",
                       {{"model_id", model_id}})
                .status,
            200);

  // Design the dual-input OCC controller (the paper's Eq. 31 weights).
  const json design_params = {
      {"variant", "dual_input"}, {"wp", 1.0}, {"v", 0.01}, {"r", {1.0, 20.0}}, {"ybar", 200.0}};
  submitted = c.post_json("/api/v1/jobs",
                          {{"kind", "design"}, {"model_id", model_id}, {"params", design_params}});
  ASSERT_EQ(submitted.status, 202) << submitted.body;
  job = wait_for_job(c, submitted.json()["id"]);
  ASSERT_EQ(job["status"], "succeeded") << job.dump();
  const int controller_id = job["result"]["controller_id"];
  const json controller = c.get("/api/v1/controllers/" + std::to_string(controller_id)).json();
  EXPECT_EQ(controller["id"], controller_id);
  EXPECT_EQ(controller["kind"], "occ_dual_input");
  const std::string model_file = (dir / "model.json").string();
  std::ofstream(model_file) << offline_model.dump();
  const json offline_controller = run_vvtctl_json(
      "design --model " + model_file + " --variant dual_input --wp 1 --v 0.01 --r 1,20 --ybar 200");
  expect_contains(controller, offline_controller, "designed controller");

  // Analyze the loop.
  submitted =
      c.post_json("/api/v1/jobs",
                  {{"kind", "analyze"}, {"model_id", model_id}, {"controller_id", controller_id}});
  ASSERT_EQ(submitted.status, 202) << submitted.body;
  job = wait_for_job(c, submitted.json()["id"]);
  ASSERT_EQ(job["status"], "succeeded") << job.dump();
  const json analysis = job["result"]["analysis"];
  EXPECT_EQ(analysis["loop"]["stable"], true) << analysis.dump();
  EXPECT_TRUE(analysis["step"].contains("metrics")) << analysis.dump();
  const std::string controller_file = (dir / "controller.json").string();
  std::ofstream(controller_file) << offline_controller.dump();
  const json offline_analysis =
      run_vvtctl_json("analyze --model " + model_file + " --controller " + controller_file);
  EXPECT_EQ(analysis, offline_analysis);

  // Metrics saw all of it.
  const std::string metrics = c.get("/metrics").body;
  for (const char* kind : {"identify", "design", "analyze"}) {
    EXPECT_NE(
        metrics.find("vvt_jobs_total{kind=\"" + std::string(kind) + "\",outcome=\"succeeded\"} 1"),
        std::string::npos)
        << kind;
  }
  EXPECT_EQ(server.terminate(), 0);
  std::filesystem::remove_all(dir);
}

TEST_P(Pipeline, VvtctlOnlineVerbsDriveTheServer) {
  const auto dir = temp_dir();
  std::string why_not;
  const auto db = test_database(GetParam(), dir, "cli", &why_not);
  if (db.empty()) {
    std::filesystem::remove_all(dir);
    GTEST_SKIP() << "PostgreSQL not available: " << why_not;
  }
  ServerProcess server(db);
  const std::string online = std::string(VVTCTL_PATH) + " ";
  const std::string flags = " --server " + server.url() + " --token " + kAdminToken;
  const std::string csv_file = (dir / "e.csv").string();
  std::ofstream(csv_file) << synthetic_experiment_csv(9);

  auto [code, out] = run_command(online + "experiments import " + csv_file + " --name cli" + flags);
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(json::parse(out)["name"], "cli");
  std::tie(code, out) = run_command(online + "experiments list" + flags);
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(json::parse(out)["total"], 1);
  std::tie(code, out) = run_command(
      online +
      "jobs submit --kind identify --experiment 1 --params '{\"markov\":20,\"order\":2}' --wait" +
      flags);
  ASSERT_EQ(code, 0) << out;
  const json job = json::parse(out);
  EXPECT_EQ(job["status"], "succeeded");
  std::tie(code, out) = run_command(online + "models get " +
                                    std::to_string(job["result"]["model_id"].get<int>()) + flags);
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(json::parse(out)["id"], job["result"]["model_id"]);
  std::tie(code, out) = run_command(online + "tokens create --name viewer --role viewer" + flags);
  ASSERT_EQ(code, 0) << out;
  const std::string viewer = json::parse(out)["token"];
  std::tie(code, out) = run_command(online + "families create --name nope --server " +
                                    server.url() + " --token " + viewer + " 2>&1");
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.find("HTTP 403"), std::string::npos) << out;
  std::tie(code, out) = run_command(online + "models get 999" + flags + " 2>&1");
  EXPECT_EQ(code, 1);
  EXPECT_NE(out.find("HTTP 404"), std::string::npos) << out;
  std::tie(code, out) = run_command(online + "health" + flags);
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(json::parse(out)["status"], "ok");
  EXPECT_EQ(server.terminate(), 0);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Backends, Pipeline,
                         ::testing::Values(DbBackend::sqlite, DbBackend::postgresql),
                         db_backend_name);

}  // namespace
}  // namespace vvt::integration
