#include "vvt/api/model_json.hpp"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "reference_data.hpp"

namespace {

using nlohmann::json;
using vvt::api::JsonError;
using vvt::api::model_from_json;
using vvt::api::model_to_json;

vvt::lti::StateSpace sample_discrete() {
  vvt::lti::StateSpace sys;
  sys.a = (Eigen::MatrixXd(2, 2) << 0.9, 0.1, -0.2, 0.7).finished();
  sys.b = (Eigen::MatrixXd(2, 1) << 1.0, 0.5).finished();
  sys.c = (Eigen::MatrixXd(1, 2) << 2.0, -1.0).finished();
  sys.d = (Eigen::MatrixXd(1, 1) << 0.25).finished();
  sys.ts = 0.005;
  return sys;
}

json sample_json() {
  return model_to_json(sample_discrete());
}

// Expects model_from_json to throw JsonError whose message contains `needle`.
void expect_error(const json& j, const std::string& needle) {
  try {
    (void)model_from_json(j);
    FAIL() << "no error for " << j.dump() << " (expected one mentioning '" << needle << "')";
  } catch (const JsonError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
        << "message '" << e.what() << "' does not mention '" << needle << "'";
  }
}

TEST(ModelJson, RoundTripIsExact) {
  const auto sys = sample_discrete();
  const json j = model_to_json(sys);
  EXPECT_EQ(j.at("domain"), "discrete");
  EXPECT_EQ(j.at("ts").get<double>(), 0.005);
  // Through text, as files and the wire carry it.
  const auto back = model_from_json(json::parse(j.dump()));
  EXPECT_EQ(back.a, sys.a);
  EXPECT_EQ(back.b, sys.b);
  EXPECT_EQ(back.c, sys.c);
  EXPECT_EQ(back.d, sys.d);
  EXPECT_EQ(back.ts, sys.ts);
}

TEST(ModelJson, RowMajorLayout) {
  const json j = sample_json();
  EXPECT_EQ(j.at("a").at(0).at(1).get<double>(), 0.1);
  EXPECT_EQ(j.at("a").at(1).at(0).get<double>(), -0.2);
  EXPECT_EQ(j.at("b").size(), 2u);
  EXPECT_EQ(j.at("b").at(1).size(), 1u);
}

TEST(ModelJson, SisoCarriesTransferFunction) {
  // G_nominal_eq25 through its canonical realisation: the written tf is the paper's.
  const auto paper = vvt::testing::paper_model("G_nominal_eq25");
  const auto sys = vvt::lti::to_state_space({paper.num, paper.den, 0.0});
  const json j = model_to_json(sys);
  EXPECT_EQ(j.at("domain"), "continuous");
  EXPECT_EQ(j.at("ts").get<double>(), 0.0);
  const auto num = vvt::api::vector_from_json(j.at("tf").at("num"), "tf.num");
  const auto den = vvt::api::vector_from_json(j.at("tf").at("den"), "tf.den");
  ASSERT_EQ(num.size(), 3);
  ASSERT_EQ(den.size(), 3);
  EXPECT_LT((num - paper.num).norm() / paper.num.norm(), 1e-13);
  EXPECT_LT((den - paper.den).norm() / paper.den.norm(), 1e-13);
}

TEST(ModelJson, MimoHasNoTransferFunction) {
  auto sys = sample_discrete();
  sys.b = Eigen::MatrixXd::Identity(2, 2);
  sys.d = Eigen::MatrixXd::Zero(1, 2);
  EXPECT_FALSE(model_to_json(sys).contains("tf"));
  EXPECT_EQ(model_from_json(model_to_json(sys)).b, sys.b);
}

TEST(ModelJson, StaticGainRoundTrip) {
  const auto k = vvt::lti::static_gain((Eigen::MatrixXd(2, 1) << 3.0, -4.0).finished(), 0.01);
  const auto back = model_from_json(json::parse(model_to_json(k).dump()));
  EXPECT_EQ(back.order(), 0);
  EXPECT_EQ(back.inputs(), 1);
  EXPECT_EQ(back.outputs(), 2);
  EXPECT_EQ(back.d, k.d);
}

TEST(ModelJson, TransferFunctionOnlyInput) {
  const json j = {
      {"domain", "continuous"}, {"ts", 0}, {"tf", {{"num", {2.0, 6.0}}, {"den", {2.0, 3.0, 1.0}}}}};
  const auto sys = model_from_json(j);
  ASSERT_EQ(sys.order(), 2);
  // 2(s+3)/(2s^2+3s+1) = (s+3)/(s^2+1.5s+0.5): controllable canonical form.
  EXPECT_DOUBLE_EQ(sys.a(0, 0), -1.5);
  EXPECT_DOUBLE_EQ(sys.a(0, 1), -0.5);
  EXPECT_DOUBLE_EQ(sys.c(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(sys.c(0, 1), 3.0);
  EXPECT_DOUBLE_EQ(sys.d(0, 0), 0.0);
}

TEST(ModelJson, TransferFunctionErrorsNameTheField) {
  expect_error({{"domain", "continuous"},
                {"ts", 0},
                {"tf", {{"num", {1.0, 2.0, 3.0}}, {"den", {1.0, 1.0}}}}},
               "model.tf: transfer function is improper");
  expect_error({{"domain", "continuous"}, {"ts", 0}, {"tf", {{"num", {1.0}}}}},
               "model.tf.den: missing");
  expect_error(
      {{"domain", "continuous"}, {"ts", 0}, {"tf", {{"num", {1.0, "x"}}, {"den", {1.0, 1.0}}}}},
      "model.tf.num[1]: expected a number");
  expect_error({{"domain", "continuous"}, {"ts", 0}, {"tf", {{"num", {1.0}}, {"den", {0.0, 0.0}}}}},
               "model.tf: transfer function: denominator is zero");
  expect_error({{"domain", "continuous"}, {"ts", 0}}, "model: needs the matrices");
}

TEST(ModelJson, WrongShapesNameTheField) {
  json j = sample_json();
  j["a"][1] = {1.0, 2.0, 3.0};
  expect_error(j, "model.a[1]: expected 2 columns, got 3");

  j = sample_json();
  j["b"] = {{1.0}};
  expect_error(j, "model.b: expected 2 rows");

  j = sample_json();
  j["c"] = {{1.0, 2.0, 3.0}};
  expect_error(j, "model.c: expected 2 columns");

  j = sample_json();
  j["d"] = {{1.0, 2.0}};
  expect_error(j, "model.d: expected 1x1, got 1x2");

  j = sample_json();
  j["a"] = {{1.0, 2.0}};
  expect_error(j, "model.a: must be square");

  j = sample_json();
  j["a"] = 3.0;
  expect_error(j, "model.a: expected an array of rows");

  j = sample_json();
  j["a"][0] = 3.0;
  expect_error(j, "model.a[0]: expected an array");
}

TEST(ModelJson, NonNumericAndNonFiniteNameTheEntry) {
  json j = sample_json();
  j["c"][0][1] = "1.5";
  expect_error(j, "model.c[0][1]: expected a number, got string");

  j = sample_json();
  j["a"][1][0] = nullptr;
  expect_error(j, "model.a[1][0]: expected a number, got null");

  j = sample_json();
  j["b"][0][0] = std::numeric_limits<double>::infinity();
  expect_error(j, "model.b[0][0]: value is not finite");

  j = sample_json();
  j["ts"] = std::nan("");
  expect_error(j, "model.ts: value is not finite");

  // (Text such as 1e400 never gets here: nlohmann::json::parse rejects it as a number overflow.)
  j = sample_json();
  j["a"][0][0] = -std::numeric_limits<double>::infinity();
  expect_error(j, "model.a[0][0]: value is not finite");
}

TEST(ModelJson, MissingFieldsAreNamed) {
  for (const std::string key : {"domain", "a", "b", "c", "d"}) {
    json j = sample_json();
    j.erase(key);
    j.erase("tf");
    expect_error(j, "model." + key + ": missing");
  }
  json j = sample_json();
  j.erase("ts");
  expect_error(j, "model.ts: missing");
  expect_error(json::array(), "model: expected an object");
}

TEST(ModelJson, DomainAndPeriodMustAgree) {
  json j = sample_json();
  j["ts"] = 0.0;
  expect_error(j, "model.ts: a discrete model needs a sample period > 0");
  j["ts"] = -0.005;
  expect_error(j, "model.ts: a discrete model needs a sample period > 0");

  j = sample_json();
  j["domain"] = "continuous";
  expect_error(j, "model.ts: a continuous model must have ts = 0");

  j = sample_json();
  j["domain"] = "analog";
  expect_error(j, "model.domain: expected \"discrete\" or \"continuous\", got \"analog\"");

  j = sample_json();
  j["domain"] = 1;
  expect_error(j, "model.domain: expected");

  // A continuous model may omit ts.
  j = sample_json();
  j["domain"] = "continuous";
  j.erase("ts");
  EXPECT_EQ(model_from_json(j).ts, 0.0);
}

TEST(ModelJson, FieldPrefixIsUsed) {
  json j = sample_json();
  j["d"] = {{"x"}};
  try {
    (void)model_from_json(j, "controller.discrete");
    FAIL();
  } catch (const JsonError& e) {
    EXPECT_EQ(std::string(e.what()), "controller.discrete.d[0][0]: expected a number, got string");
  }
}

TEST(ModelJson, NumberAndVectorHelpers) {
  const json j = {{"x", 2.5}, {"s", "no"}, {"v", {1, 2, 3}}};
  EXPECT_EQ(vvt::api::number_from_json(j, "x", "cfg"), 2.5);
  EXPECT_THROW((void)vvt::api::number_from_json(j, "y", "cfg"), JsonError);
  EXPECT_THROW((void)vvt::api::number_from_json(j, "s", "cfg"), JsonError);
  EXPECT_EQ(vvt::api::vector_from_json(j.at("v"), "cfg.v"), Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW((void)vvt::api::vector_from_json(j.at("x"), "cfg.x"), JsonError);
  EXPECT_EQ(vvt::api::vector_to_json(Eigen::Vector3d(1, 2, 3)), j.at("v"));
  EXPECT_EQ(vvt::api::matrix_from_json(json::array(), "m").size(), 0);
}

}  // namespace
