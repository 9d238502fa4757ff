#pragma once
// Model JSON (design.md §3):
//   {"domain":"discrete"|"continuous", "ts": seconds or 0, "a":[[..]], "b":[[..]], "c":[[..]],
//    "d":[[..]], "tf":{"num":[..],"den":[..]}}   matrices row-major, tf present for SISO.
// Reading accepts either the matrices or, if they are absent, "tf" alone (SISO).

#include <stdexcept>
#include <string>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "vvt/lti/state_space.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::api {

// Raised for JSON that does not describe a valid object; the message names the field path,
// e.g. "model.a[1]: expected 2 columns, got 3".
class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

nlohmann::json matrix_to_json(const Eigen::MatrixXd& m);
Eigen::MatrixXd matrix_from_json(const nlohmann::json& j, const std::string& field);
nlohmann::json vector_to_json(const Eigen::VectorXd& v);
// A finite number as itself, NaN or an infinity as null (JSON has no non-finite numbers).
nlohmann::json finite_or_null(double x);
Eigen::VectorXd vector_from_json(const nlohmann::json& j, const std::string& field);
// Reads a finite number at j[key]; JsonError naming field + key if missing or not a finite number.
double number_from_json(const nlohmann::json& j, const std::string& key, const std::string& field);

nlohmann::json model_to_json(const lti::StateSpace& sys);
// `field` prefixes error messages (e.g. "model" or "controller.discrete").
lti::StateSpace model_from_json(const nlohmann::json& j, const std::string& field = "model");

}  // namespace vvt::api
