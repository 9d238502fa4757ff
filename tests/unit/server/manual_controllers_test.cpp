// Controllers entered by hand (POST /api/v1/controllers): as a transfer function, a state space or
// a complete Controller JSON. Good ones are stored and read back unchanged; bad ones are a 4xx
// problem naming the field and leave the controllers table as it was.

#include <gtest/gtest.h>

#include <complex>
#include <string>

#include "server_test_support.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/lti/analysis.hpp"

namespace vvt::server::testing {
namespace {

using nlohmann::json;

// A discrete first-order plant at the bench period, pole 0.9, DC gain 5.
const json kPlant = {{"domain", "discrete"}, {"ts", 0.005},  {"a", {{0.9}}},
                     {"b", {{1.0}}},         {"c", {{0.5}}}, {"d", {{0.0}}}};

class ManualControllerTest : public ServerTest {
 protected:
  // Everything stored in the controllers table (read through the repository), to compare before
  // and after a rejected request.
  std::string controllers_content() {
    const auto page = app_->repos().controllers.list(std::nullopt, 1000, 0);
    std::string out = std::to_string(page.total) + ":";
    for (const auto& c : page.items) {
      out += std::to_string(c.id);
      out += '|';
      out += c.name;
      out += '|';
      out += c.body;
      out += ';';
    }
    return out;
  }

  // Posts a bad request and checks the problem, its field and that nothing was written.
  void expect_rejected_raw(const std::string& raw_body, int status, const std::string& field) {
    const std::string before = controllers_content();
    const Response r = call("POST", "/api/v1/controllers", raw_body, "application/json");
    EXPECT_EQ(r.status, status) << raw_body << " -> " << r.body;
    EXPECT_EQ(r.content_type, "application/problem+json") << r.body;
    const json j = json::parse(r.body);
    EXPECT_EQ(j.value("status", 0), status) << r.body;
    EXPECT_EQ(j.value("field", ""), field) << raw_body << " -> " << r.body;
    EXPECT_FALSE(j.value("detail", "").empty()) << r.body;
    EXPECT_EQ(controllers_content(), before) << raw_body;
  }
  void expect_rejected(const json& request, int status, const std::string& field) {
    expect_rejected_raw(request.dump(), status, field);
  }

  // Stores a request, then GETs the controller and returns its JSON.
  json store_and_read(const json& request) {
    const Response r = post_json("/api/v1/controllers", request);
    EXPECT_EQ(r.status, 201) << r.body;
    const json created = body(r);
    const auto got = call("GET", "/api/v1/controllers/" + std::to_string(created.value("id", 0)));
    EXPECT_EQ(got.status, 200) << got.body;
    const json read = body(got);
    EXPECT_EQ(read, created);  // what was returned at creation is what is stored
    return read;
  }

  int plant_id() {
    const Response r = post_json("/api/v1/models", {{"name", "plant"}, {"model", kPlant}});
    EXPECT_EQ(r.status, 201) << r.body;
    return body(r)["id"];
  }
};

std::complex<double> tf_at(const std::vector<double>& num, const std::vector<double>& den,
                           std::complex<double> s) {
  auto poly = [s](const std::vector<double>& c) {
    std::complex<double> v = 0.0;
    for (double x : c) v = v * s + x;
    return v;
  };
  return poly(num) / poly(den);
}

TEST_F(ManualControllerTest, StoresAContinuousTransferFunctionAndItsTustinDiscretisation) {
  // PI: K(s) = (0.02 s + 0.4) / s.
  const std::vector<double> num = {0.02, 0.4}, den = {1.0, 0.0};
  const json j =
      store_and_read({{"name", "pi by hand"}, {"transfer_function", {{"num", num}, {"den", den}}}});
  EXPECT_EQ(j["name"], "pi by hand");
  EXPECT_EQ(j["kind"], "manual");
  EXPECT_TRUE(j["model_id"].is_null());
  const control::Controller k = api::controller_from_json(j);
  ASSERT_TRUE(k.continuous.has_value());
  EXPECT_DOUBLE_EQ(k.discrete.ts, 0.005);  // the default bench period
  EXPECT_EQ(k.limits.u_min, control::Limits{}.u_min);
  EXPECT_EQ(k.limits.u_max, control::Limits{}.u_max);
  for (double w : {0.3, 3.0, 30.0}) {
    const std::complex<double> s(0.0, w);
    const auto expected = tf_at(num, den, s);
    EXPECT_LT(std::abs(lti::frequency_response_siso(*k.continuous, w) - expected),
              1e-12 * std::abs(expected));
    // Tustin maps s' = (2/T)(z-1)/(z+1) exactly: K_d(e^{jwT}) = K(j (2/T) tan(wT/2)).
    const double t = 0.005;
    const auto warped = tf_at(num, den, {0.0, 2.0 / t * std::tan(w * t / 2.0)});
    EXPECT_LT(std::abs(lti::frequency_response_siso(k.discrete, w) - warped),
              1e-9 * std::abs(warped));
  }
}

TEST_F(ManualControllerTest, StoresADiscreteTransferFunctionAtItsOwnPeriod) {
  const json j = store_and_read(
      {{"transfer_function", {{"num", {0.1, -0.08}}, {"den", {1.0, -1.0}}, {"ts", 0.01}}},
       {"limits", {{"u_min", -1.0}, {"u_max", 4.0}}}});
  const control::Controller k = api::controller_from_json(j);
  EXPECT_FALSE(k.continuous.has_value());
  EXPECT_DOUBLE_EQ(k.discrete.ts, 0.01);
  EXPECT_EQ(k.limits.u_min, -1.0);
  EXPECT_EQ(k.limits.u_max, 4.0);
  const double w = 20.0;
  const std::complex<double> z = std::polar(1.0, w * 0.01);
  EXPECT_LT(std::abs(lti::frequency_response_siso(k.discrete, w) - tf_at({0.1, -0.08}, {1, -1}, z)),
            1e-12);
}

TEST_F(ManualControllerTest, StoresAStateSpaceExactly) {
  const json ss = {{"domain", "discrete"}, {"ts", 0.005},         {"a", {{1.0, 0.0}, {0.5, 0.2}}},
                   {"b", {{1.0}, {0.0}}},  {"c", {{0.01, 0.03}}}, {"d", {{0.02}}}};
  const json j = store_and_read({{"state_space", ss}});
  const control::Controller k = api::controller_from_json(j);
  EXPECT_EQ(k.discrete.a, (Eigen::Matrix2d() << 1.0, 0.0, 0.5, 0.2).finished());
  EXPECT_EQ(k.discrete.c, (Eigen::RowVector2d() << 0.01, 0.03).finished());
  EXPECT_EQ(k.discrete.d(0, 0), 0.02);

  // A continuous state space gets its discrete part at the requested period.
  const json cont = {
      {"domain", "continuous"}, {"a", {{0.0}}}, {"b", {{1.0}}}, {"c", {{0.4}}}, {"d", {{0.02}}}};
  const control::Controller kc =
      api::controller_from_json(store_and_read({{"state_space", cont}, {"ts", 0.002}}));
  ASSERT_TRUE(kc.continuous.has_value());
  EXPECT_DOUBLE_EQ(kc.discrete.ts, 0.002);
}

TEST_F(ManualControllerTest, StoresAFullControllerJson) {
  const json full = {{"kind", "pi"},
                     {"discrete",
                      {{"domain", "discrete"},
                       {"ts", 0.005},
                       {"a", {{1.0}}},
                       {"b", {{1.0}}},
                       {"c", {{0.002}}},
                       {"d", {{0.02}}}}},
                     {"limits", {{"u_min", 0.5}, {"u_max", 4.5}}}};
  const json j = store_and_read({{"name", "full"}, {"controller", full}});
  EXPECT_EQ(j["kind"], "pi");
  const control::Controller k = api::controller_from_json(j);
  EXPECT_EQ(k.kind, control::ControllerKind::pi);
  EXPECT_EQ(k.discrete.c(0, 0), 0.002);
  EXPECT_EQ(k.limits.u_min, 0.5);
  EXPECT_EQ(k.limits.u_max, 4.5);
}

TEST_F(ManualControllerTest, AcceptsAControllerThatStabilisesTheNamedModel) {
  const int model = plant_id();
  // Proportional gain 0.1: closed-loop pole 0.9 - 0.5 * 0.1 = 0.85.
  const json j =
      store_and_read({{"model_id", model},
                      {"transfer_function", {{"num", {0.1}}, {"den", {1.0}}, {"ts", 0.005}}}});
  EXPECT_EQ(j["model_id"], model);
  const auto list = body(call("GET", "/api/v1/controllers?model_id=" + std::to_string(model)));
  EXPECT_EQ(list["items"].size(), 1u);
}

TEST_F(ManualControllerTest, RejectsBadTransferFunctions) {
  // Improper: more zeros than poles.
  expect_rejected(json{{"transfer_function", {{"num", {1.0, 2.0, 3.0}}, {"den", {1.0, 1.0}}}}}, 422,
                  "transfer_function");
  expect_rejected(json{{"transfer_function", {{"num", json::array()}, {"den", {1.0}}}}}, 422,
                  "transfer_function.num");
  expect_rejected(json{{"transfer_function", {{"num", {1.0}}, {"den", json::array()}}}}, 422,
                  "transfer_function.den");
  expect_rejected(json{{"transfer_function", {{"num", {1.0}}, {"den", {0.0, 0.0}}}}}, 422,
                  "transfer_function");
  expect_rejected(json{{"transfer_function", {{"num", {1.0, "x"}}, {"den", {1.0}}}}}, 400,
                  "transfer_function.num[1]");
  expect_rejected(json{{"transfer_function", {{"num", 1.0}, {"den", {1.0}}}}}, 400,
                  "transfer_function.num");
  expect_rejected(json{{"transfer_function", {{"den", {1.0}}}}}, 400, "transfer_function.num");
  expect_rejected(json{{"transfer_function", {{"num", {1.0}}, {"den", {1.0}}, {"ts", -0.1}}}}, 422,
                  "transfer_function.ts");
  expect_rejected(json{{"transfer_function", {{"num", {1.0}}, {"den", {1.0}}, {"gain", 2.0}}}}, 400,
                  "transfer_function.gain");
  // Non-finite coefficients: JSON has no NaN or infinity, and a number that overflows a double
  // (1e999) is rejected when the body is parsed.
  expect_rejected_raw(R"({"transfer_function":{"num":[1e999],"den":[1,2]}})", 400, "body");
  expect_rejected_raw(R"({"transfer_function":{"num":[1],"den":[1,-1e999]}})", 400, "body");
}

TEST_F(ManualControllerTest, RejectsBadStateSpaces) {
  json wrong_b = kPlant;
  wrong_b["b"] = {{1.0}, {2.0}};  // 2 rows for a 1-state system
  expect_rejected(json{{"state_space", wrong_b}}, 422, "state_space");
  json not_square = kPlant;
  not_square["a"] = {{0.5, 0.1}};
  expect_rejected(json{{"state_space", not_square}}, 422, "state_space");
  json mimo = kPlant;
  mimo["b"] = {{1.0, 1.0}};
  mimo["d"] = {{0.0, 0.0}};
  expect_rejected(json{{"state_space", mimo}}, 422, "state_space");
  json ragged = kPlant;
  ragged["a"] = {{0.9}, {0.1, 0.2}};
  expect_rejected(json{{"state_space", ragged}}, 422, "state_space");
  json missing = kPlant;
  missing.erase("c");
  expect_rejected(json{{"state_space", missing}}, 422, "state_space");
  json bad_domain = kPlant;
  bad_domain["domain"] = "laplace";
  expect_rejected(json{{"state_space", bad_domain}}, 422, "state_space");
  expect_rejected_raw(
      R"({"state_space":{"domain":"discrete","ts":0.005,"a":[[1e999]],"b":[[1]],"c":[[1]],"d":[[0]]}})",
      400, "body");
}

TEST_F(ManualControllerTest, RejectsBadFullControllersAndBadEnvelopes) {
  const json discrete = {{"domain", "discrete"}, {"ts", 0.005},    {"a", {{1.0}}},
                         {"b", {{1.0}}},         {"c", {{0.002}}}, {"d", {{0.02}}}};
  expect_rejected(json{{"controller", {{"kind", "pi"}}}}, 422, "controller");
  expect_rejected(json{{"controller", {{"kind", "fuzzy"}, {"discrete", discrete}}}}, 422,
                  "controller");
  json continuous_as_discrete = discrete;
  continuous_as_discrete["domain"] = "continuous";
  continuous_as_discrete.erase("ts");
  expect_rejected(json{{"controller", {{"kind", "pi"}, {"discrete", continuous_as_discrete}}}}, 422,
                  "controller");
  expect_rejected(
      json{
          {"controller",
           {{"kind", "pi"}, {"discrete", discrete}, {"limits", {{"u_min", 5.0}, {"u_max", 0.0}}}}}},
      422, "controller");

  const json tf = {{"num", {1.0}}, {"den", {1.0}}};
  expect_rejected(json{{"transfer_function", tf}, {"state_space", kPlant}}, 400, "controller");
  expect_rejected(json{{"name", "nothing"}}, 400, "transfer_function");
  expect_rejected(json{{"transfer_function", tf}, {"ts", 0.0}}, 422, "ts");
  expect_rejected(json{{"transfer_function", tf}, {"ts", "fast"}}, 400, "ts");
  expect_rejected(json{{"transfer_function", tf}, {"limits", {{"u_min", 3.0}, {"u_max", 1.0}}}},
                  422, "limits");
  expect_rejected(json{{"transfer_function", tf}, {"limits", {{"u_min", 0.0}}}}, 400,
                  "limits.u_max");
  expect_rejected(json{{"transfer_function", tf}, {"model_id", 0}}, 400, "model_id");
  expect_rejected(json{{"transfer_function", tf}, {"colour", "red"}}, 400, "colour");
  expect_rejected_raw(R"({"transfer_function":)", 400, "body");
}

TEST_F(ManualControllerTest, RejectsControllersThatDoNotStabiliseTheNamedModel) {
  const int model = plant_id();
  const std::string before_rows = controllers_content();
  // Gain 5: closed-loop pole 0.9 - 0.5 * 5 = -1.6, outside the unit circle.
  expect_rejected(json{{"model_id", model},
                       {"transfer_function", {{"num", {5.0}}, {"den", {1.0}}, {"ts", 0.005}}}},
                  422, "model_id");
  // A controller at another period than the discrete model cannot be checked against it.
  expect_rejected(json{{"model_id", model},
                       {"transfer_function", {{"num", {0.1}}, {"den", {1.0}}, {"ts", 0.01}}}},
                  422, "model_id");
  // A model that does not exist (a bad reference in the body, not a missing resource).
  expect_rejected(json{{"model_id", model + 100},
                       {"transfer_function", {{"num", {0.1}}, {"den", {1.0}}, {"ts", 0.005}}}},
                  422, "model_id");
  EXPECT_EQ(controllers_content(), before_rows);
}

}  // namespace
}  // namespace vvt::server::testing
