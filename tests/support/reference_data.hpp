#pragma once
// Access to tests/data/reference/paper-numbers.json (the paper's numbers, see tests/data/README)
// and the paper's models, for tests and benchmarks.

#include <fstream>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include "test_paths.hpp"

namespace vvt::testing {

inline const nlohmann::json& paper_numbers() {
  static const nlohmann::json numbers = [] {
    std::ifstream in(std::string(VVT_REFERENCE_DIR) + "/paper-numbers.json");
    if (!in) throw std::runtime_error("cannot open paper-numbers.json in " + VVT_REFERENCE_DIR);
    return nlohmann::json::parse(in);
  }();
  return numbers;
}

inline Eigen::VectorXd to_vector(const nlohmann::json& array) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(array.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) v(i) = array.at(static_cast<size_t>(i)).get<double>();
  return v;
}

// Numerator and denominator of a model in paper-numbers.json "models", e.g. "G_nominal_eq25".
struct PaperTf {
  Eigen::VectorXd num, den;
};
inline PaperTf paper_model(const std::string& name) {
  const auto& m = paper_numbers().at("models").at(name);
  return {to_vector(m.at("num")), to_vector(m.at("den"))};
}
inline PaperTf paper_controller(const std::string& name) {
  const auto& m = paper_numbers().at("controllers").at(name);
  return {to_vector(m.at("num")), to_vector(m.at("den"))};
}

}  // namespace vvt::testing
