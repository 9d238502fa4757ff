// What the design views plot and link, over HTTP against a real server: the job that made a model
// or a controller (job_id), one model's Bode outside any family, and the simulated steps of an
// analyze job (trajectory).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <numbers>

#include "experiment_fixture.hpp"
#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

json submit_and_wait(client::HttpClient& c, const json& job) {
  auto r = c.post_json("/api/v1/jobs", job);
  EXPECT_EQ(r.status, 202) << r.body;
  return wait_for_job(c, r.json()["id"]);
}

TEST(ModelLineage, ModelsAndControllersNameTheJobThatMadeThem) {
  if (!std::filesystem::exists(kExampleCsvPath)) GTEST_SKIP() << "missing " << kExampleCsvPath;
  const auto dir = temp_dir();
  ServerProcess server((dir / "lineage.db").string());
  auto c = server.client();
  const IdentifiedExample ex = identify_example(c);
  const json model = c.get("/api/v1/models/" + std::to_string(ex.model_id())).json();
  EXPECT_EQ(model["job_id"], ex.job["id"]) << model.dump().substr(0, 400);

  const json entered = c.post_json("/api/v1/models", {{"model",
                                                       {{"domain", "continuous"},
                                                        {"a", {{-2.0}}},
                                                        {"b", {{1.0}}},
                                                        {"c", {{4.0}}},
                                                        {"d", {{0.0}}}}}})
                           .json();
  EXPECT_TRUE(entered["job_id"].is_null()) << entered.dump();

  const json design =
      submit_and_wait(c, {{"kind", "design"},
                          {"model_id", ex.model_id()},
                          {"params", {{"variant", "pi"}, {"kp", 0.2}, {"ki", 0.1}}}});
  ASSERT_EQ(design["status"], "succeeded") << design.dump();
  const auto controller_id = design["result"]["controller_id"].get<std::int64_t>();
  const json controller = c.get("/api/v1/controllers/" + std::to_string(controller_id)).json();
  EXPECT_EQ(controller["job_id"], design["id"]);
}

TEST(ModelLineage, OneModelsBodeMatchesItsClosedFormInEitherDomain) {
  const auto dir = temp_dir();
  ServerProcess server((dir / "bode.db").string());
  auto c = server.client();
  // G(s) = 4 / (s + 2), entered; its Bode at 1 and 10 Hz in closed form.
  const json m = c.post_json("/api/v1/models", {{"model",
                                                 {{"domain", "continuous"},
                                                  {"a", {{-2.0}}},
                                                  {"b", {{1.0}}},
                                                  {"c", {{4.0}}},
                                                  {"d", {{0.0}}}}},
                                                {"operating_point", {{"rpm", 1500}}}})
                     .json();
  const std::string base = "/api/v1/models/" + std::to_string(m["id"].get<std::int64_t>());
  auto r = c.get(base + "/bode?f_lo_hz=1&f_hi_hz=10&points=2");
  ASSERT_EQ(r.status, 200) << r.body;
  const json b = r.json();
  EXPECT_EQ(b["domain"], "continuous");
  EXPECT_EQ(b["operating_point"]["rpm"], 1500.0);
  ASSERT_EQ(b["frequencies_hz"].size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const double f = b["frequencies_hz"][i].get<double>();
    const std::complex<double> g =
        4.0 / (std::complex<double>(0.0, 2 * std::numbers::pi * f) + 2.0);
    EXPECT_NEAR(b["magnitude_db"][i].get<double>(), 20 * std::log10(std::abs(g)), 1e-9);
    EXPECT_NEAR(b["phase_deg"][i].get<double>(), std::arg(g) * 180 / std::numbers::pi, 1e-9);
  }

  // A discrete model (0.5 / (z - 0.9) at 5 ms) as stored, and refused above its Nyquist frequency.
  const json d = c.post_json("/api/v1/models", {{"model",
                                                 {{"domain", "discrete"},
                                                  {"ts", 0.005},
                                                  {"a", {{0.9}}},
                                                  {"b", {{1.0}}},
                                                  {"c", {{0.5}}},
                                                  {"d", {{0.0}}}}}})
                     .json();
  const std::string dbase = "/api/v1/models/" + std::to_string(d["id"].get<std::int64_t>());
  const json bd = c.get(dbase + "/bode?f_lo_hz=1&f_hi_hz=10&points=2").json();
  EXPECT_EQ(bd["domain"], "discrete");
  const std::complex<double> z = std::polar(1.0, 2 * std::numbers::pi * 1.0 * 0.005);
  EXPECT_NEAR(bd["magnitude_db"][0].get<double>(), 20 * std::log10(std::abs(0.5 / (z - 0.9))),
              1e-9);
  auto nyquist = c.get(dbase + "/bode?f_hi_hz=150");
  EXPECT_EQ(nyquist.status, 422);
  EXPECT_EQ(nyquist.json().value("field", ""), "f_hi_hz");
  // domain=continuous: the d2c of the stored discrete model, so no Nyquist limit.
  auto continuous = c.get(dbase + "/bode?f_hi_hz=150&domain=continuous");
  ASSERT_EQ(continuous.status, 200) << continuous.body;
  EXPECT_EQ(continuous.json()["domain"], "continuous");
  EXPECT_EQ(c.get(dbase + "/bode?domain=analog").json().value("field", ""), "domain");
  EXPECT_EQ(c.get(dbase + "/bode?points=1").json().value("field", ""), "points");
  EXPECT_EQ(c.get("/api/v1/models/999/bode").status, 404);
}

TEST(ModelLineage, AnAnalyzeJobReturnsItsStepTrajectoriesWhenAsked) {
  if (!std::filesystem::exists(kExampleCsvPath)) GTEST_SKIP() << "missing " << kExampleCsvPath;
  const auto dir = temp_dir();
  ServerProcess server((dir / "trajectory.db").string());
  auto c = server.client();
  const IdentifiedExample ex = identify_example(c);
  const json design =
      submit_and_wait(c, {{"kind", "design"},
                          {"model_id", ex.model_id()},
                          {"params", {{"variant", "pi"}, {"kp", 0.2}, {"ki", 0.1}}}});
  ASSERT_EQ(design["status"], "succeeded") << design.dump();
  const json analyze = {{"kind", "analyze"},
                        {"model_id", ex.model_id()},
                        {"controller_id", design["result"]["controller_id"]}};
  json with = analyze;
  with["params"] = {{"sampled", true}, {"trajectory", true}, {"step", 10}, {"duration", 3}};
  const json job = submit_and_wait(c, with);
  ASSERT_EQ(job["status"], "succeeded") << job.dump();
  const json& a = job["result"]["analysis"];

  // The sampled bench loop: 5 ms ticks for 3 s, fewer than the 1,000 points, so every one.
  const json& s = a["sampled"]["trajectory"];
  EXPECT_EQ(s["stride"], 1);
  ASSERT_EQ(s["t"].size(), s["y"].size());
  ASSERT_EQ(s["t"].size(), s["u"].size());
  ASSERT_EQ(s["t"].size(), s["r"].size());
  ASSERT_GE(s["t"].size(), 600u);
  const auto ys = s["y"].get<std::vector<double>>();
  EXPECT_NEAR(*std::max_element(ys.begin(), ys.end()),
              a["sampled"]["metrics"]["peak_deg"].get<double>(), 1e-12);
  EXPECT_NEAR(s["t"][1].get<double>() - s["t"][0].get<double>(), a["sampled"]["ts_s"].get<double>(),
              1e-12);

  // The linear loop in the model's domain: decimated to at most 1,000 points plus the last.
  if (a["step"].is_object()) {
    const json& l = a["step"]["trajectory"];
    const auto stride = l["stride"].get<int>();
    EXPECT_LE(l["t"].size(), 1001u);
    EXPECT_NEAR(l["t"][1].get<double>() - l["t"][0].get<double>(),
                stride * a["step"]["dt_s"].get<double>(), 1e-12);
    EXPECT_NEAR(l["t"].back().get<double>(), 3.0, a["step"]["dt_s"].get<double>());
    for (const auto& r : l["r"]) EXPECT_EQ(r.get<double>(), 10.0);
  }

  // Without the option the report is as before (and as vvtctl analyze prints it).
  json without = analyze;
  without["params"] = {{"sampled", true}, {"step", 10}, {"duration", 3}};
  const json plain = submit_and_wait(c, without);
  ASSERT_EQ(plain["status"], "succeeded") << plain.dump();
  EXPECT_FALSE(plain["result"]["analysis"]["sampled"].contains("trajectory"));
  EXPECT_EQ(plain["result"]["analysis"]["sampled"]["metrics"], a["sampled"]["metrics"]);
  auto bad = c.post_json("/api/v1/jobs", {{"kind", "analyze"},
                                          {"model_id", ex.model_id()},
                                          {"controller_id", design["result"]["controller_id"]},
                                          {"params", {{"trajectory", "yes"}}}});
  EXPECT_EQ(bad.json().value("field", ""), "params.trajectory") << bad.body;
}

}  // namespace
}  // namespace vvt::integration
