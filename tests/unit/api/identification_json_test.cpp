// Issue 14: the identification JSON (vvtctl identify, the identification job's Model body) keeps
// its wire fields and adds the typed diagnostics.
#include <gtest/gtest.h>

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

}  // namespace identification_json_unit
}  // namespace vvt::api
