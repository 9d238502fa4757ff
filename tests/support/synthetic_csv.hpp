#pragma once
// Experiment CSV text of a simulated closed-loop PRBS experiment (core's synthetic experiment on
// a first-order-plus-lag plant) for the server and integration tests.

#include <sstream>
#include <string>

#include "vvt/api/experiment_csv.hpp"
#include "vvt/ident/synthetic_experiment.hpp"

namespace vvt::testing {

inline std::string synthetic_experiment_csv(int prbs_order = 9, int periods = 1) {
  lti::TransferFunction plant;
  plant.num = Eigen::VectorXd::Constant(1, 600.0);
  plant.den = Eigen::Vector3d(1.0, 35.0, 200.0);
  ident::SyntheticExperimentOptions options;
  options.prbs.order = prbs_order;
  options.prbs.periods = periods;
  const auto experiment = ident::simulate_prbs_experiment(plant, options);
  api::ExperimentMetadata meta;
  meta.kp = options.kp;
  meta.rpm = 1500;
  meta.oil_psi = 40;
  std::ostringstream out;
  api::write_experiment_csv(out, meta, experiment.record, false);
  return out.str();
}

}  // namespace vvt::testing
