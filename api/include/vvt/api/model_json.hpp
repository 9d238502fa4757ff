#pragma once
// Model JSON (design.md §3):
//   {"domain":"discrete"|"continuous", "ts": seconds or 0, "a":[[..]], "b":[[..]], "c":[[..]],
//    "d":[[..]], "tf":{"num":[..],"den":[..]}}   matrices row-major, tf present for SISO.
// Reading accepts either the matrices or, if they are absent, "tf" alone (SISO).

#include <stdexcept>
#include <string>
#include <string_view>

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

// Where a controller design is made (the `domain` of a design job and of `vvtctl design`).
enum class DesignDomain { continuous, discrete };
// "continuous" | "discrete"; InvalidArgument otherwise.
DesignDomain design_domain_from_string(std::string_view name);

// The plant a design in `domain` uses from a Model JSON. continuous: the model's continuous form
// (the "continuous" member an identified model carries, else the d2c of a discrete model, else
// the model itself). discrete: the model as it is (a continuous model stays continuous).
// The same for a plant without a stored continuous form: continuous: d2c of a discrete plant.
lti::StateSpace plant_in_domain(const lti::StateSpace& plant, DesignDomain domain);
lti::StateSpace design_plant_from_json(const nlohmann::json& model, DesignDomain domain,
                                       const std::string& field = "model");

}  // namespace vvt::api
