#include "vvt/api/model_json.hpp"

#include <cmath>

#include "vvt/error.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::api {

namespace {

using nlohmann::json;

double finite_number(const json& value, const std::string& where) {
  if (!value.is_number())
    throw JsonError(where + ": expected a number, got " + std::string(value.type_name()));
  const double v = value.get<double>();
  if (!std::isfinite(v)) throw JsonError(where + ": value is not finite");
  return v;
}

const json& required(const json& j, const std::string& key, const std::string& field) {
  if (!j.is_object())
    throw JsonError(field + ": expected an object, got " + std::string(j.type_name()));
  const auto it = j.find(key);
  if (it == j.end()) throw JsonError(field + "." + key + ": missing");
  return *it;
}

}  // namespace

json matrix_to_json(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index k = 0; k < m.cols(); ++k) row.push_back(m(i, k));
    rows.push_back(std::move(row));
  }
  return rows;
}

Eigen::MatrixXd matrix_from_json(const json& j, const std::string& field) {
  if (!j.is_array()) {
    throw JsonError(field + ": expected an array of rows, got " + std::string(j.type_name()));
  }
  const auto rows = static_cast<Eigen::Index>(j.size());
  if (rows == 0) return Eigen::MatrixXd(0, 0);
  if (!j[0].is_array()) {
    throw JsonError(field + "[0]: expected an array (matrix row), got " +
                    std::string(j[0].type_name()));
  }
  const auto cols = static_cast<Eigen::Index>(j[0].size());
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const json& row = j[static_cast<size_t>(i)];
    const std::string row_field = field + "[" + std::to_string(i) + "]";
    if (!row.is_array()) {
      throw JsonError(row_field + ": expected an array (matrix row), got " +
                      std::string(row.type_name()));
    }
    if (static_cast<Eigen::Index>(row.size()) != cols) {
      throw JsonError(row_field + ": expected " + std::to_string(cols) + " columns, got " +
                      std::to_string(row.size()));
    }
    for (Eigen::Index k = 0; k < cols; ++k) {
      m(i, k) =
          finite_number(row[static_cast<size_t>(k)], row_field + "[" + std::to_string(k) + "]");
    }
  }
  return m;
}

json finite_or_null(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

json vector_to_json(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

Eigen::VectorXd vector_from_json(const json& j, const std::string& field) {
  if (!j.is_array())
    throw JsonError(field + ": expected an array of numbers, got " + std::string(j.type_name()));
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    v(i) = finite_number(j[static_cast<size_t>(i)], field + "[" + std::to_string(i) + "]");
  }
  return v;
}

double number_from_json(const json& j, const std::string& key, const std::string& field) {
  return finite_number(required(j, key, field), field + "." + key);
}

json model_to_json(const lti::StateSpace& sys) {
  lti::validate(sys);
  json j;
  j["domain"] = sys.is_discrete() ? "discrete" : "continuous";
  j["ts"] = sys.ts;
  j["a"] = matrix_to_json(sys.a);
  j["b"] = matrix_to_json(sys.b);
  j["c"] = matrix_to_json(sys.c);
  j["d"] = matrix_to_json(sys.d);
  if (sys.is_siso()) {
    const lti::TransferFunction tf = lti::to_transfer_function(sys);
    j["tf"] = {{"num", vector_to_json(tf.num)}, {"den", vector_to_json(tf.den)}};
  }
  return j;
}

lti::StateSpace model_from_json(const json& j, const std::string& field) {
  if (!j.is_object())
    throw JsonError(field + ": expected an object, got " + std::string(j.type_name()));

  const json& domain_value = required(j, "domain", field);
  if (!domain_value.is_string()) {
    throw JsonError(field + ".domain: expected \"discrete\" or \"continuous\", got " +
                    std::string(domain_value.type_name()));
  }
  const std::string domain = domain_value.get<std::string>();
  if (domain != "discrete" && domain != "continuous") {
    throw JsonError(field + ".domain: expected \"discrete\" or \"continuous\", got \"" + domain +
                    "\"");
  }
  const bool discrete = domain == "discrete";
  double ts = 0.0;
  if (j.contains("ts")) {
    ts = number_from_json(j, "ts", field);
  } else if (discrete) {
    throw JsonError(field + ".ts: missing (a discrete model needs its sample period)");
  }
  if (discrete && ts <= 0.0) {
    throw JsonError(field + ".ts: a discrete model needs a sample period > 0, got " +
                    std::to_string(ts));
  }
  if (!discrete && ts != 0.0) {
    throw JsonError(field + ".ts: a continuous model must have ts = 0, got " + std::to_string(ts));
  }

  const bool has_any_matrix =
      j.contains("a") || j.contains("b") || j.contains("c") || j.contains("d");
  if (!has_any_matrix) {
    if (!j.contains("tf")) throw JsonError(field + ": needs the matrices a, b, c, d or a \"tf\"");
    const json& tf_json = j["tf"];
    const std::string tf_field = field + ".tf";
    lti::TransferFunction tf;
    tf.num = vector_from_json(required(tf_json, "num", tf_field), tf_field + ".num");
    tf.den = vector_from_json(required(tf_json, "den", tf_field), tf_field + ".den");
    tf.ts = ts;
    try {
      return lti::to_state_space(tf);
    } catch (const InvalidArgument& e) {
      throw JsonError(tf_field + ": " + e.what());
    }
  }

  lti::StateSpace sys;
  sys.ts = ts;
  sys.a = matrix_from_json(required(j, "a", field), field + ".a");
  sys.b = matrix_from_json(required(j, "b", field), field + ".b");
  sys.c = matrix_from_json(required(j, "c", field), field + ".c");
  sys.d = matrix_from_json(required(j, "d", field), field + ".d");
  // An order-0 model (static gain) is written with empty a/b and empty rows in c; their
  // other dimension comes from d.
  if (sys.a.size() == 0) {
    if (sys.a.rows() != 0) throw JsonError(field + ".a: must be square");
    if (sys.b.size() != 0)
      throw JsonError(field + ".b: expected 0 rows (a is empty), got " +
                      std::to_string(sys.b.rows()));
    if (sys.c.cols() != 0)
      throw JsonError(field + ".c: expected 0 columns (a is empty), got " +
                      std::to_string(sys.c.cols()));
    if (sys.c.rows() != 0 && sys.c.rows() != sys.d.rows()) {
      throw JsonError(field + ".c: expected " + std::to_string(sys.d.rows()) +
                      " rows (as d), got " + std::to_string(sys.c.rows()));
    }
    sys.a = Eigen::MatrixXd(0, 0);
    sys.b = Eigen::MatrixXd(0, sys.d.cols());
    sys.c = Eigen::MatrixXd(sys.d.rows(), 0);
  }
  if (sys.a.rows() != sys.a.cols()) {
    throw JsonError(field + ".a: must be square, got " + std::to_string(sys.a.rows()) + "x" +
                    std::to_string(sys.a.cols()));
  }
  const auto expect = [&](const char* name, const Eigen::MatrixXd& m, Eigen::Index rows,
                          Eigen::Index cols) {
    if (m.rows() != rows || m.cols() != cols) {
      throw JsonError(field + "." + name + ": expected " + std::to_string(rows) + "x" +
                      std::to_string(cols) + ", got " + std::to_string(m.rows()) + "x" +
                      std::to_string(m.cols()));
    }
  };
  const Eigen::Index n = sys.a.rows();
  if (sys.b.rows() != n) {
    throw JsonError(field + ".b: expected " + std::to_string(n) + " rows (as a), got " +
                    std::to_string(sys.b.rows()));
  }
  if (sys.c.cols() != n) {
    throw JsonError(field + ".c: expected " + std::to_string(n) + " columns (as a), got " +
                    std::to_string(sys.c.cols()));
  }
  expect("d", sys.d, sys.c.rows(), sys.b.cols());
  try {
    lti::validate(sys);
  } catch (const InvalidArgument& e) {
    throw JsonError(field + ": " + e.what());
  }
  return sys;
}

DesignDomain design_domain_from_string(std::string_view name) {
  if (name == "continuous") return DesignDomain::continuous;
  if (name == "discrete") return DesignDomain::discrete;
  throw InvalidArgument("domain must be continuous or discrete, got '" + std::string(name) + "'");
}

lti::StateSpace design_plant_from_json(const json& model, DesignDomain domain,
                                       const std::string& field) {
  if (domain == DesignDomain::continuous && model.is_object() && model.contains("continuous") &&
      !model["continuous"].is_null()) {
    return model_from_json(model["continuous"], field + ".continuous");
  }
  return plant_in_domain(model_from_json(model, field), domain);
}

lti::StateSpace plant_in_domain(const lti::StateSpace& plant, DesignDomain domain) {
  if (domain == DesignDomain::continuous && plant.is_discrete()) return lti::d2c(plant);
  return plant;
}

}  // namespace vvt::api
