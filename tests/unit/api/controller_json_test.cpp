// Controller JSON round trip, field-naming errors, and analysis JSON.

#include "vvt/api/controller_json.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "paper_plants.hpp"
#include "vvt/control/occ_design.hpp"

namespace {

using vvt::api::controller_from_json;
using vvt::api::controller_to_json;
using vvt::api::JsonError;

vvt::control::Controller designed() {
  vvt::control::OccDesignSpec s;
  s.variant = vvt::control::OccVariant::dual_input;
  s.ybar = 200.0;
  return vvt::control::design_occ_controller(vvt::testing::paper_eq27_plant(), s);
}

TEST(ControllerJson, RoundTripKeepsEverything) {
  const auto c = designed();
  const nlohmann::json j = controller_to_json(c);
  EXPECT_EQ(j.at("kind"), "occ_dual_input");
  EXPECT_EQ(j.at("continuous").at("domain"), "continuous");
  EXPECT_EQ(j.at("discrete").at("domain"), "discrete");
  EXPECT_DOUBLE_EQ(j.at("discrete").at("ts").get<double>(), 0.005);
  EXPECT_EQ(j.at("limits").at("u_min"), 0.0);
  EXPECT_EQ(j.at("limits").at("u_max"), 5.0);
  const auto& d = j.at("design");
  EXPECT_EQ(d.at("variant"), "dual_input");
  EXPECT_EQ(d.at("verdict"), "converged");
  EXPECT_NEAR(d.at("y").at(0).at(0).get<double>(), 200.0, 1e-4);
  EXPECT_EQ(d.at("iterations").size(), c.design.iterations.size());
  EXPECT_EQ(d.at("r").at(1).at(1), 20.0);

  const auto back = controller_from_json(nlohmann::json::parse(j.dump()));
  EXPECT_EQ(back.kind, c.kind);
  EXPECT_LT((back.discrete.a - c.discrete.a).norm(), 1e-12 * c.discrete.a.norm());
  EXPECT_LT((back.continuous->c - c.continuous->c).norm(), 1e-12 * c.continuous->c.norm());
  EXPECT_EQ(back.design.iterations.size(), c.design.iterations.size());
  EXPECT_DOUBLE_EQ(back.design.q(0), c.design.q(0));
  EXPECT_DOUBLE_EQ(back.design.cost, c.design.cost);
  EXPECT_EQ(back.design.closed_loop_poles_re.size(), c.design.closed_loop_poles_re.size());
  EXPECT_EQ(controller_to_json(back).dump(), j.dump());
}

TEST(ControllerJson, DesignStatusIsTypedDiagnosedAndUnknownNamesAreRefused) {
  const nlohmann::json j = controller_to_json(designed());
  const auto& d = j.at("design");
  EXPECT_EQ(d.at("method"), "iteration");
  EXPECT_EQ(d.at("update"), "secant");
  EXPECT_FALSE(d.at("verdict_detail").get<std::string>().empty());
  EXPECT_LT(d.at("diagnostics").at("control_riccati_residual").get<double>(), 1e-12);
  EXPECT_GE(d.at("diagnostics").at("filter_riccati_condition").get<double>(), 1.0);
  EXPECT_FALSE(d.contains("continuous_absent_reason"));
  for (const char* key : {"verdict", "method", "update"}) {
    nlohmann::json bad = j;
    bad["design"][key] = "sideways";
    try {
      (void)controller_from_json(bad);
      FAIL() << key << ": an unknown name was accepted";
    } catch (const JsonError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("controller.design.") + key),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(ControllerJson, MinimalManualControllerAndErrors) {
  nlohmann::json j = {
      {"kind", "manual"},
      {"discrete",
       {{"domain", "discrete"}, {"ts", 0.005}, {"tf", {{"num", {0.1}}, {"den", {1.0}}}}}}};
  const auto c = controller_from_json(j);
  EXPECT_FALSE(c.continuous.has_value());
  EXPECT_EQ(c.limits.u_max, 5.0);

  auto message = [](const nlohmann::json& bad) {
    try {
      controller_from_json(bad);
    } catch (const JsonError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  nlohmann::json bad = j;
  bad["kind"] = "fuzzy";
  EXPECT_NE(message(bad).find("controller.kind"), std::string::npos);
  bad = j;
  bad.erase("discrete");
  EXPECT_NE(message(bad).find("controller.discrete: missing"), std::string::npos);
  bad = j;
  bad["discrete"]["domain"] = "continuous";
  bad["discrete"]["ts"] = 0.0;
  EXPECT_NE(message(bad).find("controller.discrete"), std::string::npos);
  bad = j;
  bad["limits"] = {{"u_min", 5}, {"u_max", 0}};
  EXPECT_NE(message(bad).find("controller.limits"), std::string::npos);
  bad = j;
  bad["limits"] = {{"u_min", 0}};
  EXPECT_NE(message(bad).find("controller.limits.u_max"), std::string::npos);
}

TEST(AnalysisJson, InfiniteValuesBecomeNull) {
  vvt::control::StepMetrics m;
  m.settled = false;
  m.settling_time_s = std::numeric_limits<double>::infinity();
  const auto j = vvt::api::step_metrics_to_json(m);
  EXPECT_TRUE(j.at("settling_time_s").is_null());
  EXPECT_FALSE(j.at("settled").get<bool>());
  EXPECT_TRUE(j.at("definitions").contains("e_abs"));
  vvt::control::LoopAnalysis a;
  a.stable = true;
  const auto ja = vvt::api::loop_analysis_to_json(a);
  EXPECT_TRUE(ja.at("gain_margin").is_null());
  EXPECT_TRUE(ja.at("stable").get<bool>());
}

}  // namespace
