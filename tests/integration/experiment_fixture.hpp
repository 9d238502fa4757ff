#pragma once
// Experiment CSV text for tests: a simulated closed-loop PRBS experiment (core's synthetic
// experiment) and the bundled example file.

#include <fstream>
#include <sstream>
#include <string>

#include "vvt/api/experiment_csv.hpp"
#include "vvt/ident/synthetic_experiment.hpp"

namespace vvt::integration {

inline std::string synthetic_experiment_csv(int prbs_order = 9) {
  lti::TransferFunction plant;
  plant.num = Eigen::VectorXd::Constant(1, 600.0);
  plant.den = Eigen::Vector3d(1.0, 35.0, 200.0);
  ident::SyntheticExperimentOptions options;
  options.prbs.order = prbs_order;
  const auto experiment = ident::simulate_prbs_experiment(plant, options);
  api::ExperimentMetadata meta;
  meta.kp = options.kp;
  meta.rpm = 1500;
  meta.oil_psi = 40;
  std::ostringstream out;
  api::write_experiment_csv(out, meta, experiment.record, false);
  return out.str();
}

inline const std::string kExampleCsvPath =
    std::string(VVT_TEST_DATA_DIR) + "/example-prbs-1500rpm.csv";

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace vvt::integration
