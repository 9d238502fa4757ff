#pragma once
// Experiment CSV text for the integration tests: a simulated closed-loop PRBS experiment
// (tests/support/synthetic_csv.hpp) and the bundled example file.

#include <fstream>
#include <sstream>
#include <string>

#include "synthetic_csv.hpp"
#include "test_paths.hpp"

namespace vvt::integration {

using vvt::testing::synthetic_experiment_csv;

inline const std::string kExampleCsvPath =
    std::string(VVT_TEST_DATA_DIR) + "/example-prbs-1500rpm.csv";

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace vvt::integration
