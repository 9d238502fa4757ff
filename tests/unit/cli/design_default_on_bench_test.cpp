// The default of `vvtctl design` is the design that works on the bench. A new user's path, run as
// the real binary: simulate the paper's PRBS identification experiment, identify, design the
// dual-input OCC with no --domain (Eq. 31 weights), then step-test it and the PI baseline on the
// simulated phaser. The default design must not overshoot more than the PI on the 20 deg advance
// step (a discrete design on the 5 ms model, the old default, overshot 8-10 deg against the PI's
// 4-7 deg at the Table 3 points). Uses only public outputs: the CSVs and the Controller JSON.

#include "cli_runner.hpp"

#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "vvt/api/experiment_csv.hpp"
#include "vvt/control/step_metrics.hpp"

namespace {

using namespace vvt::cli_testing;

struct Overshoot {
  double deg = 0.0;
  bool settled = false;
};

// Overshoot of the 0 -> 20 deg advance step of a `--steps 0,20,0 --hold 3` step test.
Overshoot advance_step_overshoot(const std::string& csv_text) {
  std::istringstream in(csv_text);
  const vvt::api::ExperimentCsv csv = vvt::api::read_experiment_csv(in);
  const auto& rec = csv.record;
  const double t0 = 3.0, t1 = 6.0;  // the second hold: r = 20 deg
  std::vector<double> t, y;
  for (Eigen::Index i = 0; i < rec.y_time.size(); ++i) {
    if (rec.y_time(i) >= t0 && rec.y_time(i) < t1) {
      t.push_back(rec.y_time(i));
      y.push_back(rec.y(i));
    }
  }
  EXPECT_GT(t.size(), 50u) << "too few cam measurements in the advance step";
  vvt::control::StepMetricsOptions o;
  o.t0 = t0;
  o.y_initial = 0.0;
  o.y_final = 20.0;
  o.band_deg = 1.0;
  const auto m = vvt::control::step_metrics(
      Eigen::Map<const Eigen::VectorXd>(t.data(), static_cast<Eigen::Index>(t.size())),
      Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(y.size())),
      Eigen::VectorXd(), o);
  return {m.overshoot_deg, m.settled};
}

TEST(DesignDefaultOnBench, TheDefaultDualInputDesignOvershootsNoMoreThanThePi) {
  const CliRun prbs = vvtctl("simulate --plan prbs_id --rpm 1500 --oil-psi 60 --seed 7");
  ASSERT_EQ(prbs.code, 0) << prbs.err;
  const fs::path prbs_csv = write_file("prbs.csv", prbs.out);
  // The paper's 2nd-order model (as the campaign identifies it). The automatic order picks 1 on
  // this experiment, with a residual warning: an identification matter, not the design's.
  const CliRun model = vvtctl("identify " + prbs_csv.string() + " --order 2");
  ASSERT_EQ(model.code, 0) << model.err;
  const fs::path model_json = write_file("model.json", model.out);

  // No --domain: the default.
  const CliRun occ =
      vvtctl("design --model " + model_json.string() + " --variant dual_input --r 1,20 --ybar 200");
  ASSERT_EQ(occ.code, 0) << occ.err;
  const auto controller = nlohmann::json::parse(occ.out);
  EXPECT_EQ(controller.at("kind"), "occ_dual_input");
  EXPECT_EQ(controller.at("design").at("domain"), "continuous");
  const fs::path occ_json = write_file("occ.json", occ.out);

  // Two of the Table 3 operating points: the nominal one and a slow, low-pressure one.
  for (const char* point : {"--rpm 1500 --oil-psi 60", "--rpm 1000 --oil-psi 45"}) {
    const std::string step =
        std::string("simulate --plan step_test --steps 0,20,0 --hold 3 ") + point + " --seed 3 ";
    const CliRun with_occ = vvtctl(step + "--controller " + occ_json.string());
    ASSERT_EQ(with_occ.code, 0) << with_occ.err;
    const CliRun with_pi = vvtctl(step + "--pi 0.2,0.1");
    ASSERT_EQ(with_pi.code, 0) << with_pi.err;
    const Overshoot o = advance_step_overshoot(with_occ.out);
    const Overshoot p = advance_step_overshoot(with_pi.out);
    EXPECT_LE(o.deg, p.deg) << point << ": OCC overshoot " << o.deg << " deg, PI " << p.deg;
    EXPECT_TRUE(o.settled) << point << ": the OCC step did not settle within 1 deg";
  }
}

TEST(DesignDefaultOnBench, AnExplicitDiscreteDomainStillGivesTheDirectDiscreteDesign) {
  const CliRun prbs = vvtctl("simulate --plan prbs_id --rpm 1500 --oil-psi 60 --seed 7");
  ASSERT_EQ(prbs.code, 0) << prbs.err;
  const CliRun model =
      vvtctl("identify " + write_file("prbs2.csv", prbs.out).string() + " --order 2");
  ASSERT_EQ(model.code, 0) << model.err;
  const fs::path model_json = write_file("model2.json", model.out);
  const CliRun d = vvtctl("design --model " + model_json.string() +
                          " --variant dual_input --r 1,20 --ybar 200 --domain discrete");
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(nlohmann::json::parse(d.out).at("design").at("domain"), "discrete");
  const CliRun bad = vvtctl("design --model " + model_json.string() +
                            " --variant dual_input --ybar 200 --domain sampled");
  EXPECT_EQ(bad.code, 2);
  EXPECT_TRUE(bad.out.empty());
  EXPECT_NE(bad.err.find("--domain"), std::string::npos) << bad.err;
}

}  // namespace
