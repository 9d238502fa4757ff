// GET /api/v1/models/{id}/validation over real HTTP: an identified model of the example
// experiment reproduces its closed-loop output (a small nrmse), a model with three times the gain
// does not, and bad queries are 4xx problems naming the field.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "experiment_fixture.hpp"
#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

TEST(ModelValidation, TheIdentifiedModelFitsItsExperimentAndAWrongOneDoesNot) {
  const auto dir = temp_dir();
  ServerProcess server((dir / "validation.db").string());
  auto c = server.client();
  const IdentifiedExample identified = identify_example(c);
  const auto experiment_id = identified.experiment_id;
  const auto model_id = identified.model_id();
  const std::string path = "/api/v1/models/" + std::to_string(model_id) + "/validation";

  auto good = c.get(path);
  ASSERT_EQ(good.status, 200) << good.body;
  const json v = good.json();
  EXPECT_EQ(v["experiment_id"], experiment_id);  // the model's own experiment by default
  const auto n = v["y_time"].size();
  ASSERT_GT(n, 100u);
  EXPECT_EQ(v["y_measured"].size(), n);
  EXPECT_EQ(v["y_model"].size(), n);
  EXPECT_EQ(v["r"].size(), n);
  // The identification's own closed-loop fit scores the same data in the same units.
  EXPECT_LT(v["nrmse"].get<double>(), 0.5) << v["nrmse"];
  // The example CSV has no nominal_deg: the loop is taken at rest at its first reference (2 deg).
  EXPECT_EQ(v["reference_nominal"], 2.0) << v.dump().substr(0, 300);
  // It was made around 14 deg (tests/tools/make_example_csv.cpp): compared from the first
  // instant, that start fits better than the first reference does.
  const json from_first = c.get(path + "?settle_s=0").json();
  const json at_rest = c.get(path + "?settle_s=0&reference_nominal=14").json();
  EXPECT_EQ(at_rest["reference_nominal"], 14.0);
  EXPECT_LT(at_rest["nrmse"].get<double>(), from_first["nrmse"].get<double>());

  // The same continuous model with three times the gain, entered by hand.
  json wrong = c.get("/api/v1/models/" + std::to_string(model_id)).json()["continuous"];
  for (auto& row : wrong["c"])
    for (auto& x : row) x = x.get<double>() * 3.0;
  wrong.erase("tf");
  auto created = c.post_json("/api/v1/models", {{"name", "3x gain"}, {"model", wrong}});
  ASSERT_EQ(created.status, 201) << created.body;
  const auto wrong_id = created.json()["id"].get<std::int64_t>();
  const std::string wrong_path = "/api/v1/models/" + std::to_string(wrong_id) + "/validation";
  // Not identified from an experiment: it must be named.
  auto unnamed = c.get(wrong_path);
  EXPECT_EQ(unnamed.status, 422) << unnamed.body;
  EXPECT_EQ(unnamed.json()["field"], "experiment_id") << unnamed.body;
  auto bad = c.get(wrong_path + "?experiment_id=" + std::to_string(experiment_id));
  ASSERT_EQ(bad.status, 200) << bad.body;
  EXPECT_GT(bad.json()["nrmse"].get<double>(), 2.0 * v["nrmse"].get<double>());

  auto settle = c.get(path + "?settle_s=1e6");
  EXPECT_EQ(settle.status, 422) << settle.body;
  EXPECT_EQ(settle.json()["field"], "settle_s") << settle.body;
  EXPECT_EQ(c.get(path + "?bogus=1").status, 400);
  EXPECT_EQ(c.get("/api/v1/models/999/validation").status, 404);
  ASSERT_EQ(server.terminate(), 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vvt::integration
