// Issue 14: the identification JSON (vvtctl identify, the identification job's Model body) keeps
// its wire fields and adds the typed diagnostics.
#include <gtest/gtest.h>

#include <cmath>

#include "vvt/api/identification_json.hpp"
#include "vvt/ident/identify.hpp"
#include "vvt/ident/synthetic_experiment.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::api {
namespace identification_json_unit {

TEST(IdentificationJson, CarriesTypedDiagnostics) {
  // The paper's nominal plant (Eq. 25) in the bench loop, 20 ms measurements, order-11 PRBS.
  const lti::TransferFunction plant{Eigen::Vector3d(0.0003, -0.06, 647.2),
                                    Eigen::Vector3d(1.0, 7.615, 20.67), 0.0};
  ident::SyntheticExperimentOptions so;
  so.prbs = {11, 12.0, 1, 2};
  so.noise_std_deg = 0.3;
  const ident::SyntheticExperiment ex = ident::simulate_prbs_experiment(plant, so);
  ident::IdentifyOptions o;
  o.order = 2;
  const ident::IdentificationResult r = ident::identify(ex.record, o);
  const nlohmann::json j = identification_to_json(r);
  // The existing wire fields, unchanged.
  for (const char* key :
       {"continuous", "closed_loop", "markov", "model_markov", "singular_values", "eigenvalues",
        "order", "q", "method", "output_offset", "fit", "warnings", "covariance"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* key :
       {"closed_loop_output_nrmse", "markov_nrmse", "eigenvalue_gap_ratio", "max_pole_magnitude",
        "estimator", "estimator_condition", "estimator_solver"}) {
    EXPECT_TRUE(j["fit"].contains(key)) << key;
  }
  // The diagnostics.
  ASSERT_TRUE(j.contains("diagnostics"));
  const nlohmann::json& d = j["diagnostics"];
  EXPECT_EQ(d["confidence"], 0.99);
  EXPECT_EQ(d["estimator_solver"], "lu");
  EXPECT_DOUBLE_EQ(d["estimator_condition"].get<double>(), r.fit.estimator_condition);
  EXPECT_DOUBLE_EQ(d["pole_radius"].get<double>(), r.fit.max_pole_magnitude);
  EXPECT_GT(d["closed_loop_pole_radius"].get<double>(), 0.9);
  EXPECT_LT(d["closed_loop_pole_radius"].get<double>(), 1.0);
  EXPECT_GT(d["residual_samples"].get<int>(), 1000);
  for (const char* test : {"whiteness", "cross_correlation"}) {
    const nlohmann::json& t = d[test];
    EXPECT_EQ(t["lags"], 20) << test;
    EXPECT_GT(t["threshold"].get<double>(), 30.0) << test;  // chi-square 99 %, 20 dof: 37.6
    EXPECT_TRUE(t["passed"].is_boolean()) << test;
    EXPECT_GT(t["correlation_band"].get<double>(), 0.0) << test;
  }
  // The direct method's residual is not correlated with the excitation.
  EXPECT_TRUE(d["cross_correlation"]["passed"].get<bool>()) << d.dump();
}

// The refinement's report and, when asked, the uncertainty band and covariance, in the units and
// on the grid the Model JSON promises (issue 14).
TEST(IdentificationJson, CarriesTheRefinementAndTheUncertainty) {
  const lti::TransferFunction plant{Eigen::Vector2d(-0.06, 647.2),
                                    Eigen::Vector3d(1.0, 7.615, 20.67), 0.0};
  ident::SyntheticExperimentOptions so;
  so.prbs = {11, 12.0, 1, 2};
  so.noise_std_deg = 0.3;
  const ident::SyntheticExperiment ex = ident::simulate_prbs_experiment(plant, so);
  ident::IdentifyOptions o;
  o.order = 2;
  o.uncertainty = true;
  const ident::IdentificationResult r = ident::identify(ex.record, o);
  const nlohmann::json j = identification_to_json(r);
  const nlohmann::json& f = j.at("refinement");
  EXPECT_EQ(f.at("method"), "oe");
  EXPECT_EQ(f.at("status"), "converged");
  EXPECT_TRUE(f.at("converged").get<bool>());
  EXPECT_TRUE(f.at("applied").get<bool>());
  EXPECT_GT(f.at("iterations").get<int>(), 0);
  EXPECT_LT(f.at("final_cost").get<double>(), f.at("initial_cost").get<double>());
  EXPECT_NEAR(f.at("cost_reduction").get<double>(),
              1.0 - f.at("final_cost").get<double>() / f.at("initial_cost").get<double>(), 1e-12);
  EXPECT_GT(f.at("jacobian_condition").get<double>(), 1.0);
  const nlohmann::json& u = j.at("uncertainty");
  EXPECT_EQ(u.at("level"), 0.95);
  EXPECT_EQ(u.at("method"), "delta");
  const nlohmann::json& b = u.at("bode");
  ASSERT_EQ(b.at("f_hz").size(), 100u);
  EXPECT_DOUBLE_EQ(b.at("f_hz").front().get<double>(), 0.1);
  EXPECT_NEAR(b.at("f_hz").back().get<double>(), 20.0, 1e-12);
  // 20 Hz / 0.1 Hz over 99 steps: a constant ratio.
  EXPECT_NEAR(b.at("f_hz")[1].get<double>() / b.at("f_hz")[0].get<double>(),
              std::pow(200.0, 1.0 / 99.0), 1e-12);
  for (std::size_t k = 0; k < 100; ++k) {
    EXPECT_LT(b.at("mag_lo")[k].get<double>(), b.at("mag")[k].get<double>());
    EXPECT_GT(b.at("mag_hi")[k].get<double>(), b.at("mag")[k].get<double>());
    EXPECT_LT(b.at("phase_lo_deg")[k].get<double>(), b.at("phase_hi_deg")[k].get<double>());
  }
  // deg/V: at 0.1 Hz the magnitude is near the DC gain 647.2 / 20.67 = 31.3.
  EXPECT_NEAR(b.at("mag")[0].get<double>(), 31.3, 1.5);
  const nlohmann::json& cov = u.at("parameter_covariance");
  ASSERT_EQ(cov.size(), 5u);  // a1, a0, b1, b0, y_op
  EXPECT_EQ(u.at("parameter_names"), nlohmann::json({"a1", "a0", "b1", "b0", "y_op"}));
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_GT(cov[i][i].get<double>(), 0.0);
    for (std::size_t k = 0; k < 5; ++k)
      EXPECT_DOUBLE_EQ(cov[i][k].get<double>(), cov[k][i].get<double>());
  }
  // Without the flag, no band.
  o.uncertainty = false;
  EXPECT_FALSE(identification_to_json(ident::identify(ex.record, o)).contains("uncertainty"));
}

}  // namespace identification_json_unit
}  // namespace vvt::api
