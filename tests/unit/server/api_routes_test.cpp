// The REST routes through Application::handle, without sockets.

#include <gtest/gtest.h>

#include <sstream>

#include "server_test_support.hpp"
#include "vvt/api/model_json.hpp"

namespace vvt::server::testing {
namespace {

using nlohmann::json;

void expect_problem(const Response& r, int status, const std::string& field = "") {
  EXPECT_EQ(r.status, status) << r.body;
  EXPECT_EQ(r.content_type, "application/problem+json") << r.body;
  const auto j = json::parse(r.body);
  EXPECT_EQ(j["status"], status);
  EXPECT_TRUE(j.contains("type") && j.contains("title") && j.contains("detail")) << r.body;
  if (!field.empty()) {
    EXPECT_EQ(j.value("field", ""), field) << r.body;
  }
}

const json kFirstOrderModel = {{"domain", "discrete"}, {"ts", 0.005},  {"a", {{0.9}}},
                               {"b", {{1.0}}},         {"c", {{0.5}}}, {"d", {{0.0}}}};

TEST_F(ServerTest, HealthIsPublicAndReportsTheSchemaVersion) {
  auto r = call("GET", "/api/v1/health", "", "", "");
  ASSERT_EQ(r.status, 200) << r.body;
  auto j = body(r);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["database"], "ok");
  EXPECT_GE(j["schema_version"].get<int>(), 1);
}

TEST_F(ServerTest, ResourcesNeedAValidToken) {
  expect_problem(call("GET", "/api/v1/models", "", "", ""), 401);
  expect_problem(call("GET", "/api/v1/models", "", "", "wrong-token"), 401);
  auto r =
      app_->handle(make_request("GET", "/api/v1/models", "", {{"Authorization", "Basic abc"}}));
  expect_problem(r, 401);
  EXPECT_EQ(call("GET", "/api/v1/models").status, 200);
}

TEST_F(ServerTest, RolesLimitWhatATokenMayDo) {
  const std::string viewer = token_for("viewer");
  const std::string op = token_for("operator");
  EXPECT_EQ(call("GET", "/api/v1/models", "", "", viewer).status, 200);
  expect_problem(post_json("/api/v1/families", {{"name", "f"}}, viewer), 403);
  EXPECT_EQ(post_json("/api/v1/families", {{"name", "f"}}, op).status, 201);
  expect_problem(post_json("/api/v1/tokens", {{"name", "x"}, {"role", "admin"}}, op), 403);
  expect_problem(call("GET", "/api/v1/tokens", "", "", op), 403);
}

TEST_F(ServerTest, RevokedTokensStopWorking) {
  auto created = post_json("/api/v1/tokens", {{"name", "temp"}, {"role", "operator"}});
  ASSERT_EQ(created.status, 201);
  const auto secret = body(created)["token"].get<std::string>();
  const auto id = body(created)["id"].get<int>();
  EXPECT_EQ(call("GET", "/api/v1/models", "", "", secret).status, 200);  // now cached
  EXPECT_EQ(call("DELETE", "/api/v1/tokens/" + std::to_string(id)).status, 204);
  expect_problem(call("GET", "/api/v1/models", "", "", secret), 401);
  expect_problem(call("DELETE", "/api/v1/tokens/" + std::to_string(id)), 409);
  // The list never shows secrets or hashes.
  auto list = body(call("GET", "/api/v1/tokens"));
  for (const auto& t : list["items"]) {
    EXPECT_FALSE(t.contains("token"));
    EXPECT_FALSE(t.contains("hash"));
  }
}

TEST_F(ServerTest, TokensAreStoredHashed) {
  const std::string secret = token_for("viewer");
  // At the SQL level, so the SQLite file itself (these tests run on SQLite).
  ASSERT_NE(app_->storage().sqlite_store(), nullptr);
  app_->storage().sqlite_store()->write([&](Database& db) {
    auto s = db.prepare("SELECT hash FROM tokens");
    while (s->step()) {
      EXPECT_EQ(s->text(0).size(), 64u);
      EXPECT_EQ(s->text(0).find(secret), std::string::npos);
    }
  });
}

TEST_F(ServerTest, ImportsAnExperimentCsvAndExportsItAgain) {
  const std::string csv = example_csv();
  auto r = call("POST", "/api/v1/experiments?name=run%201", csv, "text/csv");
  ASSERT_EQ(r.status, 201) << r.body;
  auto e = body(r);
  EXPECT_EQ(e["name"], "run 1");
  EXPECT_EQ(e["kind"], "import");
  EXPECT_EQ(e["operating_point"]["rpm"], 1500.0);
  EXPECT_EQ(e["kp"], 0.1);
  const int id = e["id"];
  std::istringstream original_in(csv);
  const auto original = api::read_experiment_csv(original_in);
  EXPECT_EQ(e["tick_count"], original.record.r.size());
  EXPECT_EQ(e["measurement_count"], original.record.y.size());

  auto exported = call("GET", "/api/v1/experiments/" + std::to_string(id) + "/samples.csv");
  ASSERT_EQ(exported.status, 200);
  EXPECT_EQ(exported.content_type, "text/csv");
  std::istringstream back_in(exported.body);
  const auto back = api::read_experiment_csv(back_in);
  EXPECT_EQ(back.record.r, original.record.r);
  EXPECT_EQ(back.record.u, original.record.u);
  EXPECT_EQ(back.record.y, original.record.y);
  EXPECT_EQ(back.record.y_time.size(), original.record.y_time.size());
  EXPECT_EQ(back.metadata.rpm, original.metadata.rpm);

  auto samples = body(call("GET", "/api/v1/experiments/" + std::to_string(id) + "/samples"));
  EXPECT_EQ(samples["r"].size(), static_cast<size_t>(original.record.r.size()));
  EXPECT_EQ(samples["y"][3].get<double>(), original.record.y(3));
}

TEST_F(ServerTest, ListsExperimentsFilteredByBenchKindStatusRpmAndDate) {
  const std::string csv = example_csv();  // "# rpm: 1500"
  const auto at_rpm = [&](const std::string& rpm) {
    std::string text = csv;
    const auto at = text.find("# rpm: 1500");
    EXPECT_NE(at, std::string::npos);
    text.replace(at, 11, "# rpm: " + rpm);
    return text;
  };
  for (const char* rpm : {"1000", "1500", "1800"}) {
    ASSERT_EQ(call("POST", "/api/v1/experiments", at_rpm(rpm), "text/csv").status, 201);
  }
  const auto total = [&](const std::string& query) {
    auto r = call("GET", "/api/v1/experiments?" + query);
    EXPECT_EQ(r.status, 200) << query << ": " << r.body;
    return body(r).value("total", -1);
  };
  EXPECT_EQ(total(""), 3);
  EXPECT_EQ(total("rpm_min=1200"), 2);
  EXPECT_EQ(total("rpm_min=1200&rpm_max=1600"), 1);
  EXPECT_EQ(total("rpm_max=1000"), 1);  // inclusive
  EXPECT_EQ(total("kind=import&status=complete"), 3);
  EXPECT_EQ(total("kind=prbs"), 0);
  EXPECT_EQ(total("status=running"), 0);
  EXPECT_EQ(total("created_after=2000-01-01"), 3);
  EXPECT_EQ(total("created_before=2000-01-01"), 0);
  EXPECT_EQ(total("created_after=2999-01-01T00:00:00Z"), 0);
  EXPECT_EQ(total("created_before=2999-01-01T00:00:00.5Z"), 3);
  EXPECT_EQ(total("bench_id=7"), 0);
  auto page = body(call("GET", "/api/v1/experiments?rpm_min=1200&limit=1"));
  ASSERT_EQ(page["items"].size(), 1u);
  EXPECT_EQ(page["total"], 2);
  EXPECT_EQ(page["items"][0]["operating_point"]["rpm"], 1500.0);

  expect_problem(call("GET", "/api/v1/experiments?kind=bench"), 400, "kind");
  expect_problem(call("GET", "/api/v1/experiments?status=done"), 400, "status");
  expect_problem(call("GET", "/api/v1/experiments?rpm_min=fast"), 400, "rpm_min");
  expect_problem(call("GET", "/api/v1/experiments?rpm_min=2000&rpm_max=1000"), 422, "rpm_min");
  for (const char* bad : {"2026-13", "2026-12-25T08:30", "2026-12-25 08:30:00Z", "yesterday",
                          "2026-12-25T08:30:00.Z"}) {
    expect_problem(call("GET", std::string("/api/v1/experiments?created_after=") + bad), 400,
                   "created_after");
  }
  expect_problem(call("GET", "/api/v1/experiments?date=2026-12-25"), 400, "date");
}

TEST_F(ServerTest, RejectsBadExperimentImports) {
  expect_problem(call("POST", "/api/v1/experiments", example_csv(), "application/json"), 415,
                 "Content-Type");
  expect_problem(call("POST", "/api/v1/experiments", "t,r,u,y\n0,1,2,x\n", "text/csv"), 400,
                 "body");
  std::string flat = "# input_period_s: 0.005\nt,r,u,y\n";
  for (int k = 0; k < 100; ++k) {
    flat += std::to_string(k * 0.005) + ",14,2.5," + (k % 4 == 0 ? "14" : "") + "\n";
  }
  expect_problem(call("POST", "/api/v1/experiments", flat, "text/csv"), 422, "r");
  expect_problem(call("POST", "/api/v1/experiments?bench_id=99", example_csv(), "text/csv"), 422,
                 "bench_id");
  expect_problem(call("POST", "/api/v1/experiments?colour=red", example_csv(), "text/csv"), 400,
                 "colour");
  EXPECT_EQ(body(call("GET", "/api/v1/experiments"))["total"], 0);
}

TEST_F(ServerTest, ModelsAreValidatedAndReturnedWithTheirId) {
  auto r =
      post_json("/api/v1/models",
                {{"name", "m"}, {"model", kFirstOrderModel}, {"operating_point", {{"rpm", 1500}}}});
  ASSERT_EQ(r.status, 201) << r.body;
  const int id = body(r)["id"];
  auto got = call("GET", "/api/v1/models/" + std::to_string(id));
  ASSERT_EQ(got.status, 200);
  auto j = body(got);
  EXPECT_EQ(j["id"], id);
  EXPECT_EQ(j["domain"], "discrete");
  EXPECT_EQ(j["a"][0][0], 0.9);
  EXPECT_EQ(j["operating_point"]["rpm"], 1500.0);
  // The stored Model JSON reads back through the shared mapping.
  const auto sys = api::model_from_json(j);
  EXPECT_DOUBLE_EQ(sys.c(0, 0), 0.5);

  json bad = kFirstOrderModel;
  bad["b"] = json::array({json::array({1.0, 2.0})});
  bad["d"] = json::array({json::array({0.0})});
  expect_problem(post_json("/api/v1/models", {{"model", bad}}), 422, "model");
  expect_problem(post_json("/api/v1/models", {{"model", kFirstOrderModel}, {"colour", 1}}), 400,
                 "colour");
  expect_problem(post_json("/api/v1/models", {{"name", 5}, {"model", kFirstOrderModel}}), 400,
                 "name");
  expect_problem(post_json("/api/v1/models", {{"name", "x"}}), 400, "model");
  expect_problem(call("GET", "/api/v1/models/abc"), 400, "id");
  expect_problem(call("GET", "/api/v1/models/999"), 404);
}

TEST_F(ServerTest, FamiliesCollectModelsWithANominalChoiceAndBodeData) {
  auto f = post_json("/api/v1/families", {{"name", "phaser A"}});
  ASSERT_EQ(f.status, 201) << f.body;
  const std::string fam = "/api/v1/families/" + std::to_string(body(f)["id"].get<int>());
  expect_problem(post_json("/api/v1/families", {{"name", "phaser A"}}), 409, "name");

  const int m1 = body(post_json(
      "/api/v1/models", {{"model", kFirstOrderModel}, {"operating_point", {{"rpm", 1500}}}}))["id"];
  json second = kFirstOrderModel;
  second["a"] = {{0.8}};
  const int m2 = body(
      post_json("/api/v1/models", {{"model", second}, {"operating_point", {{"rpm", 1000}}}}))["id"];
  EXPECT_EQ(post_json(fam + "/models", {{"model_id", m1}}).status, 200);
  EXPECT_EQ(post_json(fam + "/models", {{"model_id", m2}}).status, 200);
  expect_problem(post_json(fam + "/models", {{"model_id", m2}}), 409, "model_id");
  expect_problem(post_json(fam + "/models", {{"model_id", 777}}), 422, "model_id");

  auto family = body(call("GET", fam));
  ASSERT_EQ(family["models"].size(), 2u);
  EXPECT_EQ(family["models"][0]["id"], m2);  // ordered by rpm
  EXPECT_TRUE(family["nominal_model_id"].is_null());

  auto nominal = call("PUT", fam + "/nominal", json{{"model_id", m1}}.dump(), "application/json");
  ASSERT_EQ(nominal.status, 200) << nominal.body;
  EXPECT_EQ(body(nominal)["nominal_model_id"], m1);
  expect_problem(call("DELETE", fam + "/models/" + std::to_string(m1)), 409, "model_id");
  expect_problem(call("DELETE", "/api/v1/models/" + std::to_string(m1)), 409);

  auto bode = call("GET", fam + "/bode?f_lo_hz=1&f_hi_hz=10&points=3");
  ASSERT_EQ(bode.status, 200) << bode.body;
  auto b = body(bode);
  ASSERT_EQ(b["frequencies_hz"].size(), 3u);
  EXPECT_NEAR(b["frequencies_hz"][0].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(b["frequencies_hz"][2].get<double>(), 10.0, 1e-9);
  ASSERT_EQ(b["models"].size(), 2u);
  // |G(e^{jwT})| of 0.5 / (z - 0.9) at 1 Hz, computed here independently.
  const std::complex<double> z = std::polar(1.0, 2 * M_PI * 1.0 * 0.005);
  const double expected_db = 20 * std::log10(std::abs(0.5 / (z - 0.9)));
  for (const auto& m : b["models"]) {
    if (m["model_id"] == m1) {
      EXPECT_NEAR(m["magnitude_db"][0].get<double>(), expected_db, 1e-9);
    }
  }
  expect_problem(call("GET", fam + "/bode?f_hi_hz=500"), 422, "f_hi_hz");
  expect_problem(call("GET", fam + "/bode?points=abc"), 400, "points");

  EXPECT_EQ(call("DELETE", fam + "/models/" + std::to_string(m2)).status, 200);
  expect_problem(call("DELETE", fam), 409);
}

TEST_F(ServerTest, JobSubmissionsAreCheckedBeforeTheyAreQueued) {
  expect_problem(post_json("/api/v1/jobs", {{"kind", "bake"}}), 422, "kind");
  expect_problem(post_json("/api/v1/jobs", {{"kind", "identify"}}), 400, "experiment_id");
  expect_problem(post_json("/api/v1/jobs", {{"kind", "identify"}, {"experiment_id", "1"}}), 400,
                 "experiment_id");
  expect_problem(post_json("/api/v1/jobs", {{"kind", "identify"}, {"experiment_id", 5}}), 422,
                 "experiment_id");
  expect_problem(
      post_json("/api/v1/jobs",
                {{"kind", "identify"}, {"experiment_id", 1}, {"params", {{"order", -1}}}}),
      422, "params.order");
  expect_problem(post_json("/api/v1/jobs",
                           {{"kind", "identify"}, {"experiment_id", 1}, {"params", {{"ordr", 3}}}}),
                 400, "params.ordr");
  expect_problem(call("POST", "/api/v1/jobs", "{\"kind\":", "application/json"), 400, "body");
  expect_problem(call("POST", "/api/v1/jobs", "[1,2]", "application/json"), 400, "body");
  expect_problem(call("POST", "/api/v1/jobs", "{}", "text/plain"), 415);
  EXPECT_EQ(body(call("GET", "/api/v1/jobs"))["total"], 0);
}

TEST_F(ServerTest, ListsPaginate) {
  for (int i = 0; i < 5; ++i) {
    std::string name = "f";  // appended: GCC 12 -O3 warns falsely on "f" + std::to_string(i)
    name += std::to_string(i);
    ASSERT_EQ(post_json("/api/v1/families", {{"name", name}}).status, 201);
  }
  auto page = body(call("GET", "/api/v1/families?limit=2&offset=2"));
  EXPECT_EQ(page["total"], 5);
  ASSERT_EQ(page["items"].size(), 2u);
  EXPECT_EQ(page["items"][0]["name"], "f2");
  EXPECT_EQ(page["next"], "/api/v1/families?limit=2&offset=4");
  auto last = body(call("GET", "/api/v1/families?limit=2&offset=4"));
  EXPECT_EQ(last["items"].size(), 1u);
  EXPECT_TRUE(last["next"].is_null());
  expect_problem(call("GET", "/api/v1/families?limit=0"), 400, "limit");
  expect_problem(call("GET", "/api/v1/families?limit=5000"), 400, "limit");
  expect_problem(call("GET", "/api/v1/families?offset=-1"), 400, "offset");
}

TEST_F(ServerTest, StaticFilesStayInsideTheWebRoot) {
  auto index = call("GET", "/", "", "", "");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(index.body, "<h1>index</h1>");
  EXPECT_EQ(call("GET", "/sub/app.js", "", "", "").content_type, "text/javascript; charset=utf-8");
  for (const char* path : {"/../secret.txt", "/sub/../../secret.txt", "/%2e%2e/secret.txt",
                           "/sub/%2e%2e/%2e%2e/secret.txt", "/..%2fsecret.txt", "/nothing.html",
                           "/sub/..\\..\\secret.txt"}) {
    auto r = call("GET", path, "", "", "");
    EXPECT_EQ(r.status, 404) << path;
    EXPECT_EQ(r.body.find("top secret"), std::string::npos) << path;
  }
  std::filesystem::create_symlink(dir_ / "secret.txt", dir_ / "web" / "link.txt");
  EXPECT_EQ(call("GET", "/link.txt", "", "", "").status, 404);
  expect_problem(call("POST", "/index.html", "", "", ""), 405);
}

TEST_F(ServerTest, UnknownPathsAndMethodsAreProblems) {
  expect_problem(call("GET", "/api/v1/nothing"), 404);
  auto r = call("PATCH", "/api/v1/models/1");
  expect_problem(r, 405);
  bool has_allow = false;
  for (const auto& [name, value] : r.headers) has_allow = has_allow || name == "Allow";
  EXPECT_TRUE(has_allow);
}

TEST_F(ServerTest, BodiesOverTheLimitAre413) {
  app_.reset();
  config_.max_body_bytes = 1 << 20;
  app_ = std::make_unique<Application>(config_);
  expect_problem(call("POST", "/api/v1/experiments", std::string((1 << 20) + 1, 'x'), "text/csv"),
                 413);
}

TEST_F(ServerTest, MetricsCountRequestsByRouteAndStatus) {
  call("GET", "/api/v1/models");
  call("GET", "/api/v1/models/5");
  auto r = call("GET", "/metrics", "", "", "");
  ASSERT_EQ(r.status, 200);
  EXPECT_NE(
      r.body.find(
          "vvt_http_requests_total{route=\"/api/v1/models\",method=\"GET\",status=\"200\"} 1"),
      std::string::npos)
      << r.body;
  EXPECT_NE(r.body.find("route=\"/api/v1/models/{id}\",method=\"GET\",status=\"404\"} 1"),
            std::string::npos);
  EXPECT_NE(r.body.find("vvt_http_request_duration_seconds_bucket{le=\"+Inf\"} 2"),
            std::string::npos);
  EXPECT_NE(r.body.find("vvt_database_size_bytes "), std::string::npos);
  EXPECT_NE(r.body.find("vvt_database_log_bytes "), std::string::npos);
  EXPECT_NE(r.body.find("vvt_database_checkpoints_total{mode=\"passive\"} "), std::string::npos);
  EXPECT_NE(r.body.find("vvt_database_checkpoints_incomplete_total "), std::string::npos);
}

TEST_F(ServerTest, UnknownMethodsShareOneMetricsLabel) {
  for (int i = 0; i < 50; ++i) {
    std::string method = "M";  // appended, as above
    method += std::to_string(i);
    call(method, "/api/v1/models");
  }
  call("BREW", "/no/such/route");
  auto r = call("GET", "/metrics", "", "", "");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.body.find("method=\"M1"), std::string::npos) << r.body;
  EXPECT_EQ(r.body.find("BREW"), std::string::npos) << r.body;
  EXPECT_NE(r.body.find("route=\"unmatched\",method=\"other\",status=\"405\"} 50"),
            std::string::npos)
      << r.body;
  EXPECT_NE(r.body.find("route=\"static\",method=\"other\",status=\"405\"} 1"), std::string::npos)
      << r.body;
}

TEST_F(ServerTest, CancelsQueuedJobsAndRefusesToCancelFinishedOnes) {
  // Workers are not started in these tests: the job stays queued.
  ASSERT_EQ(call("POST", "/api/v1/experiments", example_csv(), "text/csv").status, 201);
  auto submitted = post_json(
      "/api/v1/jobs",
      {{"kind", "identify"}, {"experiment_id", 1}, {"params", {{"markov", 20}, {"order", 2}}}});
  ASSERT_EQ(submitted.status, 202) << submitted.body;
  auto job = body(submitted);
  EXPECT_EQ(job["status"], "queued");
  EXPECT_EQ(job["kind"], "identify");
  EXPECT_TRUE(job["result"].is_null());
  EXPECT_TRUE(job["error"].is_null());
  const std::string path = "/api/v1/jobs/" + std::to_string(job["id"].get<int>());
  auto cancelled = call("POST", path + "/cancel");
  ASSERT_EQ(cancelled.status, 200);
  EXPECT_EQ(body(cancelled)["status"], "cancelled");
  expect_problem(call("POST", path + "/cancel"), 409);
  auto rerun = call("POST", path + "/rerun");
  ASSERT_EQ(rerun.status, 202);
  EXPECT_EQ(body(rerun)["rerun_of"], job["id"]);
}

// Issue 14: a plan's PRBS order outside the generator's taps (6 .. 16) is a 422 naming the field,
// before anything reaches a bench (checked with no agent connected).
TEST_F(ServerTest, BenchExperimentPlanErrorsNameTheField) {
  auto created = post_json("/api/v1/benches", {{"name", "rig-14"}, {"driver", "sim"}});
  ASSERT_EQ(created.status, 201) << created.body;
  const std::string path =
      "/api/v1/benches/" + std::to_string(body(created)["id"].get<long>()) + "/experiments";
  for (int order : {2, 5, 17, 20}) {
    expect_problem(post_json(path, {{"plan", {{"kind", "prbs_id"}, {"prbs_order", order}}}}), 422,
                   "plan.prbs_order");
  }
  expect_problem(post_json(path, {{"plan", {{"kind", "prbs_id"}, {"kq", 1}}}}), 422, "plan.kq");
  // A valid order gets past the plan to the bench, which has no agent.
  EXPECT_EQ(post_json(path, {{"plan", {{"kind", "prbs_id"}, {"prbs_order", 9}}}}).status, 409);
}

}  // namespace
}  // namespace vvt::server::testing
