// Writes the bundled example experiment (tests/data/example-prbs-1500rpm.csv) with the project's
// own tools: the paper's 1500 rpm bench loop (P gain 0.1 V/deg on the held 20 ms measurement,
// inverse PRBS order 13, 14 +- 12 deg, 5 ms ticks, 1-degree quantisation, 0.2 deg noise, seed 2011)
// around the nominal model G_nominal_eq25 of Ren & Zhu (2011), one PRBS period (81.91 s).
//   usage: make_example_csv OUT.csv

#include <fstream>
#include <iostream>

#include "vvt/api/experiment_csv.hpp"
#include "vvt/ident/synthetic_experiment.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_example_csv OUT.csv\n";
    return 2;
  }
  vvt::lti::TransferFunction plant;
  plant.num = Eigen::Vector3d(0.0003, -0.06, 647.2);  // G_nominal_eq25
  plant.den = Eigen::Vector3d(1.0, 7.615, 20.67);
  vvt::ident::SyntheticExperimentOptions o;
  o.output_every_ticks = 4;
  o.kp = 0.1;
  o.prbs = {13, 12.0, 1, 1};
  o.reference_nominal_deg = 14.0;
  o.quantization_deg = 1.0;
  o.noise_std_deg = 0.2;
  o.seed = 2011;
  const vvt::ident::SyntheticExperiment ex = vvt::ident::simulate_prbs_experiment(plant, o);

  vvt::api::ExperimentMetadata meta;
  meta.input_period_s = o.input_period_s;
  meta.kp = o.kp;
  meta.rpm = 1500;
  meta.oil_psi = 60;
  meta.bench = "synthetic";
  meta.other["plant"] = "G_nominal_eq25 (0.0003 s^2 - 0.06 s + 647.2)/(s^2 + 7.615 s + 20.67)";
  meta.other["generated_by"] =
      "tests/tools/make_example_csv.cpp: cmake --build BUILD --target make_example_csv && "
      "BUILD/tests/make_example_csv tests/data/example-prbs-1500rpm.csv";
  std::ofstream out(argv[1]);
  if (!out) {
    std::cerr << "make_example_csv: cannot write " << argv[1] << "\n";
    return 1;
  }
  vvt::api::write_experiment_csv(out, meta, ex.record, false);
  return out ? 0 : 1;
}
