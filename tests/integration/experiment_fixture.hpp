#pragma once
// Experiment CSV text for the integration tests: a simulated closed-loop PRBS experiment
// (tests/support/synthetic_csv.hpp) and the bundled example file.

#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "server_process.hpp"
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

// Imports the example experiment and identifies its 2nd-order model (markov 40), as a user's
// first steps would; throws with the server's answer if either fails.
struct IdentifiedExample {
  std::int64_t experiment_id = 0;
  nlohmann::json job;  // the finished identify job
  std::int64_t model_id() const { return job["result"]["model_id"].get<std::int64_t>(); }
};
inline IdentifiedExample identify_example(client::HttpClient& c) {
  auto e = c.post_csv("/api/v1/experiments", read_file(kExampleCsvPath));
  if (e.status != 201) throw std::runtime_error("import: " + e.body);
  IdentifiedExample out;
  out.experiment_id = e.json()["id"].get<std::int64_t>();
  auto submitted = c.post_json("/api/v1/jobs", {{"kind", "identify"},
                                                {"experiment_id", out.experiment_id},
                                                {"params", {{"markov", 40}, {"order", 2}}}});
  if (submitted.status != 202) throw std::runtime_error("identify: " + submitted.body);
  out.job = wait_for_job(c, submitted.json()["id"]);
  if (out.job["status"] != "succeeded") throw std::runtime_error("identify: " + out.job.dump());
  return out;
}

}  // namespace vvt::integration
