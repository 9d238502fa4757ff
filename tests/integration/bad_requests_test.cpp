// A catalogue of bad requests against a real server: each gets the right status and a problem
// body, and the database content is identical afterwards.

#include <gtest/gtest.h>

#include <sstream>

#include "experiment_fixture.hpp"
#include "raw_http.hpp"
#include "server_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

struct BadRequest {
  std::string name;
  std::string method;
  std::string target;
  std::string content_type;
  std::string body;
  std::string token;  // "" = no Authorization header
  int status;
  std::string field = "";  // expected "field" member, if any
};

TEST(BadRequests, EachGetsItsStatusAndAProblemAndNothingChanges) {
  const auto dir = temp_dir();
  const std::string db = (dir / "bad.db").string();
  ServerProcess server(db, {}, {"--max-body-mb", "1"});
  auto admin = server.client();

  // Some content to protect, and tokens of each kind.
  auto viewer = admin.post_json("/api/v1/tokens", {{"name", "v"}, {"role", "viewer"}})
                    .json()["token"]
                    .get<std::string>();
  auto op = admin.post_json("/api/v1/tokens", {{"name", "o"}, {"role", "operator"}})
                .json()["token"]
                .get<std::string>();
  auto revoked = admin.post_json("/api/v1/tokens", {{"name", "r"}, {"role", "admin"}}).json();
  ASSERT_EQ(admin.del("/api/v1/tokens/" + std::to_string(revoked["id"].get<int>())).status, 204);
  const std::string revoked_token = revoked["token"];
  const std::string csv = synthetic_experiment_csv();
  auto experiment = admin.post_csv("/api/v1/experiments", csv);
  ASSERT_EQ(experiment.status, 201) << experiment.body;
  const json model = {{"domain", "discrete"}, {"ts", 0.005},  {"a", {{0.9}}},
                      {"b", {{1.0}}},         {"c", {{0.5}}}, {"d", {{0.0}}}};
  auto m = admin.post_json("/api/v1/models", {{"model", model}});
  ASSERT_EQ(m.status, 201) << m.body;
  const std::string model_id = std::to_string(m.json()["id"].get<int>());
  auto f = admin.post_json("/api/v1/families", {{"name", "fam"}});
  ASSERT_EQ(f.status, 201);
  const std::string fam = "/api/v1/families/" + std::to_string(f.json()["id"].get<int>());
  ASSERT_EQ(admin.post_json(fam + "/models", {{"model_id", std::stoi(model_id)}}).status, 200);
  ASSERT_EQ(admin.put_json(fam + "/nominal", {{"model_id", std::stoi(model_id)}}).status, 200);
  auto other = admin.post_json("/api/v1/models", {{"model", model}});
  const int other_model = other.json()["id"];

  const std::string before = dump_database(db);
  const std::string A = kAdminToken;
  const std::string J = "application/json";
  std::string flat_csv = "# input_period_s: 0.005\nt,r,u,y\n";
  for (int k = 0; k < 200; ++k)
    flat_csv += std::to_string(k * 0.005) + ",14,2.5," + (k % 4 ? "" : "14") + "\n";
  const std::string sql = "x'); DROP TABLE models; --";

  const std::vector<BadRequest> catalogue = {
      // Malformed JSON and wrong shapes (400)
      {"truncated JSON", "POST", "/api/v1/jobs", J, "{\"kind\":", A, 400, "body"},
      {"trailing comma", "POST", "/api/v1/jobs", J, "{\"kind\":\"identify\",\"experiment_id\":1,}",
       A, 400, "body"},
      {"array body", "POST", "/api/v1/jobs", J, "[1,2,3]", A, 400, "body"},
      {"string body", "POST", "/api/v1/jobs", J, "\"identify\"", A, 400, "body"},
      {"empty body", "POST", "/api/v1/jobs", J, "", A, 400, "body"},
      {"invalid UTF-8 string", "POST", "/api/v1/families", J, "{\"name\":\"\xff\xfe\"}", A, 400,
       "body"},
      {"kind wrong type", "POST", "/api/v1/jobs", J, R"({"kind":5,"experiment_id":1})", A, 400,
       "kind"},
      {"id as string", "POST", "/api/v1/jobs", J, R"({"kind":"identify","experiment_id":"1"})", A,
       400, "experiment_id"},
      {"id fractional", "POST", "/api/v1/jobs", J, R"({"kind":"identify","experiment_id":1.5})", A,
       400, "experiment_id"},
      {"id negative", "POST", "/api/v1/jobs", J, R"({"kind":"identify","experiment_id":-3})", A,
       400, "experiment_id"},
      {"params not an object", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"params":3})", A, 400, "params"},
      {"param wrong type", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"params":{"markov":"many"}})", A, 400,
       "params.markov"},
      {"param boolean as number", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"params":{"drift":1}})", A, 400, "params.drift"},
      {"unknown field", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"colour":"red"})", A, 400, "colour"},
      {"unknown param", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"params":{"ordr":3}})", A, 400, "params.ordr"},
      {"missing kind", "POST", "/api/v1/jobs", J, R"({"experiment_id":1})", A, 400, "kind"},
      {"missing experiment", "POST", "/api/v1/jobs", J, R"({"kind":"identify"})", A, 400,
       "experiment_id"},
      {"design without model", "POST", "/api/v1/jobs", J, R"({"kind":"design","params":{}})", A,
       400, "model_id"},
      {"analyze without controller", "POST", "/api/v1/jobs", J,
       R"({"kind":"analyze","model_id":1})", A, 400, "controller_id"},
      {"family without name", "POST", "/api/v1/families", J, R"({"description":"d"})", A, 400,
       "name"},
      {"token role wrong type", "POST", "/api/v1/tokens", J, R"({"name":"n","role":["admin"]})", A,
       400, "role"},
      // Semantically invalid (422)
      {"unknown job kind", "POST", "/api/v1/jobs", J, R"({"kind":"bake","experiment_id":1})", A,
       422, "kind"},
      {"negative order", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"params":{"order":-1}})", A, 422, "params.order"},
      {"unknown covariance source", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"params":{"covariance":"both"}})", A, 422,
       "params.covariance"},
      {"unknown refinement", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"params":{"refine":"lm"}})", A, 422,
       "params.refine"},
      {"uncertainty without refinement", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"params":{"refine":"none","uncertainty":true}})", A,
       422, "params.uncertainty"},
      {"uncertainty of a data-covariance model", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"params":{"covariance":"data","uncertainty":true}})",
       A, 422, "params.uncertainty"},
      {"unknown OCC update rule", "POST", "/api/v1/jobs", J,
       R"({"kind":"design","model_id":)" + model_id + R"(,"params":{"ybar":50,"update":"newton"}})",
       A, 422, "params.update"},
      {"design limits upside down", "POST", "/api/v1/jobs", J,
       R"({"kind":"design","model_id":)" + model_id +
           R"(,"params":{"ybar":50,"limits":{"u_min":5,"u_max":0}}})",
       A, 422, "params.limits"},
      {"design limits incomplete", "POST", "/api/v1/jobs", J,
       R"({"kind":"design","model_id":)" + model_id + R"(,"params":{"limits":{"u_min":0}}})", A,
       400, "params.limits.u_max"},
      {"absent experiment", "POST", "/api/v1/jobs", J, R"({"kind":"identify","experiment_id":999})",
       A, 422, "experiment_id"},
      {"absent family for job", "POST", "/api/v1/jobs", J,
       R"({"kind":"identify","experiment_id":1,"family_id":999})", A, 422, "family_id"},
      {"CSV without excitation", "POST", "/api/v1/experiments", "text/csv", flat_csv, A, 422, "r"},
      {"model with mismatched matrices", "POST", "/api/v1/models", J,
       R"({"model":{"domain":"discrete","ts":0.005,"a":[[0.9]],"b":[[1,2]],"c":[[1]],"d":[[0]]}})",
       A, 422, "model"},
      {"nominal outside family", "PUT", fam + "/nominal", J, json{{"model_id", other_model}}.dump(),
       A, 422, "model_id"},
      {"bench with unknown driver", "POST", "/api/v1/benches", J, R"({"name":"b","driver":"warp"})",
       A, 422, "driver"},
      {"SQL in token role", "POST", "/api/v1/tokens", J,
       json{{"name", "n"}, {"role", "admin' OR '1'='1"}}.dump(), A, 422, "role"},
      // SQL metacharacters elsewhere
      {"SQL in family name with unknown field", "POST", "/api/v1/families", J,
       json{{"name", sql}, {"x", 1}}.dump(), A, 400, "x"},
      {"SQL in path id", "GET", "/api/v1/models/1%27%20OR%20%271%27=%271", "", "", A, 400, "id"},
      {"SQL in query filter", "GET", "/api/v1/models?family_id=1%20OR%201=1", "", "", A, 400,
       "family_id"},
      {"SQL in experiment name with bad CSV", "POST",
       "/api/v1/experiments?name=" + client::url_encode(sql), "text/csv", "t,r,u,y\n0,1,x,\n", A,
       400, "body"},
      // Media types (415)
      {"job as text/plain", "POST", "/api/v1/jobs", "text/plain",
       R"({"kind":"identify","experiment_id":1})", A, 415, "Content-Type"},
      {"job without content type", "POST", "/api/v1/jobs", "",
       R"({"kind":"identify","experiment_id":1})", A, 415, "Content-Type"},
      {"CSV as JSON", "POST", "/api/v1/experiments", J, csv, A, 415, "Content-Type"},
      // Malformed CSV (400)
      {"CSV non-numeric", "POST", "/api/v1/experiments", "text/csv",
       "t,r,u,y\n0,1,2,abc\n0.005,1,2,\n", A, 400, "body"},
      {"CSV missing column", "POST", "/api/v1/experiments", "text/csv", "t,r,y\n0,1,2\n", A, 400,
       "body"},
      // Bad ids and paths (400/404/405)
      {"id not a number", "GET", "/api/v1/models/abc", "", "", A, 400, "id"},
      {"id zero", "GET", "/api/v1/controllers/0", "", "", A, 400, "id"},
      {"id overflow", "GET", "/api/v1/jobs/99999999999999999999999", "", "", A, 400, "id"},
      {"absent model", "GET", "/api/v1/models/99999", "", "", A, 404},
      {"absent experiment delete", "DELETE", "/api/v1/experiments/99999", "", "", A, 404},
      {"absent job cancel", "POST", "/api/v1/jobs/99999/cancel", "", "", A, 404},
      {"unknown path", "GET", "/api/v1/nothing", "", "", A, 404},
      {"wrong method", "PATCH", "/api/v1/models/" + model_id, J, "{}", A, 405},
      {"bad limit", "GET", "/api/v1/models?limit=abc", "", "", A, 400, "limit"},
      {"unknown query parameter", "GET", "/api/v1/models?sort=name", "", "", A, 400, "sort"},
      // Path traversal (404, never a file outside web/)
      {"dot-dot", "GET", "/../../etc/passwd", "", "", "", 404},
      {"encoded dot-dot", "GET", "/%2e%2e/%2e%2e/etc/passwd", "", "", "", 404},
      {"encoded slash", "GET", "/..%2f..%2fetc%2fpasswd", "", "", "", 404},
      {"api dot-dot", "GET", "/api/v1/../../etc/passwd", "", "", "", 404},
      {"bad escape", "GET", "/%zz", "", "", "", 400, "target"},
      // Authentication and authorisation (401/403)
      {"missing token", "GET", "/api/v1/models", "", "", "", 401, "Authorization"},
      {"wrong token", "GET", "/api/v1/models", "", "", "vvt_not_a_real_token", 401,
       "Authorization"},
      {"revoked token", "GET", "/api/v1/models", "", "", revoked_token, 401, "Authorization"},
      {"viewer creates family", "POST", "/api/v1/families", J, R"({"name":"v"})", viewer, 403,
       "Authorization"},
      {"viewer submits job", "POST", "/api/v1/jobs", J, R"({"kind":"identify","experiment_id":1})",
       viewer, 403, "Authorization"},
      {"viewer deletes model", "DELETE", "/api/v1/models/" + model_id, "", "", viewer, 403,
       "Authorization"},
      {"viewer imports CSV", "POST", "/api/v1/experiments", "text/csv", csv, viewer, 403,
       "Authorization"},
      {"operator creates token", "POST", "/api/v1/tokens", J, R"({"name":"x","role":"admin"})", op,
       403, "Authorization"},
      {"operator registers bench", "POST", "/api/v1/benches", J, R"({"name":"b"})", op, 403,
       "Authorization"},
      // Conflicts (409)
      {"duplicate family", "POST", "/api/v1/families", J, R"({"name":"fam"})", A, 409, "name"},
      {"delete nominal model", "DELETE", "/api/v1/models/" + model_id, "", "", A, 409},
      {"delete family with models", "DELETE", fam, "", "", A, 409},
      {"revoke revoked token", "DELETE",
       "/api/v1/tokens/" + std::to_string(revoked["id"].get<int>()), "", "", A, 409},
  };
  ASSERT_GE(catalogue.size(), 40u);

  for (const auto& bad : catalogue) {
    std::string raw =
        bad.method + " " + bad.target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n";
    if (!bad.token.empty()) raw += "Authorization: Bearer " + bad.token + "\r\n";
    if (!bad.content_type.empty()) raw += "Content-Type: " + bad.content_type + "\r\n";
    raw += "Content-Length: " + std::to_string(bad.body.size()) + "\r\n\r\n" + bad.body;
    const auto r = raw_http(server.port(), raw);
    EXPECT_EQ(r.status, bad.status) << bad.name << ": " << r.head << "\n" << r.body;
    EXPECT_NE(r.head.find("Content-Type: application/problem+json"), std::string::npos)
        << bad.name << ": " << r.head;
    const auto problem = json::parse(r.body, nullptr, false);
    ASSERT_TRUE(problem.is_object()) << bad.name << ": " << r.body;
    EXPECT_EQ(problem.value("status", 0), bad.status) << bad.name;
    EXPECT_FALSE(problem.value("detail", "").empty()) << bad.name;
    if (!bad.field.empty()) {
      EXPECT_EQ(problem.value("field", ""), bad.field) << bad.name << ": " << r.body;
    }
    EXPECT_EQ(r.body.find("root:"), std::string::npos) << bad.name;  // no /etc/passwd
  }

  // Over the body limit (1 MiB here): refused from the Content-Length, before the body is read.
  const auto huge = raw_http(
      server.port(), "POST /api/v1/experiments HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer " + A +
                         "\r\nContent-Type: text/csv\r\nContent-Length: 5000000\r\n\r\n");
  EXPECT_EQ(huge.status, 413) << huge.head;
  EXPECT_NE(huge.head.find("application/problem+json"), std::string::npos);

  EXPECT_EQ(dump_database(db), before) << "a bad request changed the database";
  server.terminate();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vvt::integration
