#include "vvt/api/controller_json.hpp"

#include <cmath>
#include <optional>
#include <string_view>

#include "vvt/error.hpp"

namespace vvt::api {

namespace {

using nlohmann::json;

json design_to_json(const control::DesignInfo& d) {
  json j;
  j["variant"] = d.variant;
  j["domain"] = d.domain;
  j["method"] = d.method ? std::string(control::to_string(*d.method)) : std::string();
  j["verdict"] = std::string(control::to_string(d.verdict));
  j["verdict_detail"] = std::string(control::describe(d.verdict));
  j["alpha"] = d.alpha;
  if (d.update) j["update"] = std::string(control::to_string(*d.update));
  j["r"] = matrix_to_json(d.r);
  j["wp"] = matrix_to_json(d.wp);
  j["v"] = matrix_to_json(d.v);
  j["ybar"] = d.ybar.size() > 0 ? vector_to_json(d.ybar) : json(nullptr);
  j["q"] = vector_to_json(d.q);
  j["y"] = matrix_to_json(d.y);
  j["u"] = matrix_to_json(d.u);
  j["cost"] = d.cost;
  json its = json::array();
  for (const auto& it : d.iterations) {
    its.push_back(
        {{"q", vector_to_json(it.q)}, {"y", matrix_to_json(it.y)}, {"u", matrix_to_json(it.u)}});
  }
  j["iterations"] = std::move(its);
  json poles = json::array();
  for (size_t i = 0; i < d.closed_loop_poles_re.size(); ++i) {
    poles.push_back(json::array({d.closed_loop_poles_re[i], d.closed_loop_poles_im[i]}));
  }
  j["closed_loop_poles"] = std::move(poles);
  if (d.diagnostics) {
    const control::LqgDiagnostics& g = *d.diagnostics;
    j["diagnostics"] = {{"control_riccati_residual", g.control_residual},
                        {"filter_riccati_residual", g.filter_residual},
                        {"covariance_residual", g.covariance_residual},
                        {"control_riccati_condition", g.control_condition},
                        {"filter_riccati_condition", g.filter_condition}};
  }
  if (!d.continuous_absent_reason.empty())
    j["continuous_absent_reason"] = d.continuous_absent_reason;
  return j;
}

std::string optional_string(const json& j, const char* key, const std::string& field) {
  if (!j.contains(key) || j[key].is_null()) return {};
  if (!j[key].is_string()) throw JsonError(field + "." + key + ": expected a string");
  return j[key].get<std::string>();
}

// An enum given by its name; absent, null or "" is none. A name the parser does not know is an
// error naming the field.
template <typename Parse>
auto optional_enum(const json& j, const char* key, const std::string& field, Parse parse)
    -> std::optional<decltype(parse(std::string_view()))> {
  const std::string name = optional_string(j, key, field);
  if (name.empty()) return std::nullopt;
  try {
    return parse(name);
  } catch (const InvalidArgument& e) {
    throw JsonError(field + "." + key + ": " + e.what());
  }
}

Eigen::MatrixXd optional_matrix(const json& j, const char* key, const std::string& field) {
  if (!j.contains(key) || j[key].is_null()) return {};
  return matrix_from_json(j[key], field + "." + key);
}

Eigen::VectorXd optional_vector(const json& j, const char* key, const std::string& field) {
  if (!j.contains(key) || j[key].is_null()) return {};
  return vector_from_json(j[key], field + "." + key);
}

control::DesignInfo design_from_json(const json& j, const std::string& field) {
  if (!j.is_object())
    throw JsonError(field + ": expected an object, got " + std::string(j.type_name()));
  control::DesignInfo d;
  d.variant = optional_string(j, "variant", field);
  d.domain = optional_string(j, "domain", field);
  d.method = optional_enum(j, "method", field, control::design_method_from_string);
  d.verdict = optional_enum(j, "verdict", field, control::design_verdict_from_string)
                  .value_or(control::DesignVerdict::given);
  if (j.contains("alpha")) d.alpha = number_from_json(j, "alpha", field);
  d.update = optional_enum(j, "update", field, control::occ_update_from_string);
  d.continuous_absent_reason = optional_string(j, "continuous_absent_reason", field);
  if (j.contains("diagnostics") && !j["diagnostics"].is_null()) {
    const json& g = j["diagnostics"];
    const std::string f = field + ".diagnostics";
    if (!g.is_object()) throw JsonError(f + ": expected an object");
    d.diagnostics = control::LqgDiagnostics{number_from_json(g, "control_riccati_residual", f),
                                            number_from_json(g, "filter_riccati_residual", f),
                                            number_from_json(g, "covariance_residual", f),
                                            number_from_json(g, "control_riccati_condition", f),
                                            number_from_json(g, "filter_riccati_condition", f)};
  }
  if (j.contains("cost")) d.cost = number_from_json(j, "cost", field);
  d.r = optional_matrix(j, "r", field);
  d.wp = optional_matrix(j, "wp", field);
  d.v = optional_matrix(j, "v", field);
  d.ybar = optional_vector(j, "ybar", field);
  d.q = optional_vector(j, "q", field);
  d.y = optional_matrix(j, "y", field);
  d.u = optional_matrix(j, "u", field);
  if (j.contains("iterations")) {
    const json& its = j["iterations"];
    if (!its.is_array()) throw JsonError(field + ".iterations: expected an array");
    for (size_t i = 0; i < its.size(); ++i) {
      const std::string f = field + ".iterations[" + std::to_string(i) + "]";
      d.iterations.push_back({optional_vector(its[i], "q", f), optional_matrix(its[i], "y", f),
                              optional_matrix(its[i], "u", f)});
    }
  }
  if (j.contains("closed_loop_poles")) {
    const Eigen::MatrixXd p =
        matrix_from_json(j["closed_loop_poles"], field + ".closed_loop_poles");
    if (p.size() > 0 && p.cols() != 2)
      throw JsonError(field + ".closed_loop_poles: expected [re, im] pairs");
    for (Eigen::Index i = 0; i < p.rows() && p.size() > 0; ++i) {
      d.closed_loop_poles_re.push_back(p(i, 0));
      d.closed_loop_poles_im.push_back(p(i, 1));
    }
  }
  return d;
}

}  // namespace

json controller_to_json(const control::Controller& c) {
  control::validate(c);
  json j;
  j["kind"] = std::string(control::to_string(c.kind));
  j["continuous"] = c.continuous ? model_to_json(*c.continuous) : json(nullptr);
  j["discrete"] = model_to_json(c.discrete);
  j["design"] = design_to_json(c.design);
  j["limits"] = {{"u_min", c.limits.u_min}, {"u_max", c.limits.u_max}};
  return j;
}

control::Controller controller_from_json(const json& j, const std::string& field) {
  if (!j.is_object())
    throw JsonError(field + ": expected an object, got " + std::string(j.type_name()));
  control::Controller c;
  if (!j.contains("kind") || !j["kind"].is_string())
    throw JsonError(field + ".kind: missing or not a string");
  try {
    c.kind = control::controller_kind_from_string(j["kind"].get<std::string>());
  } catch (const InvalidArgument& e) {
    throw JsonError(field + ".kind: " + e.what());
  }
  if (!j.contains("discrete")) throw JsonError(field + ".discrete: missing");
  c.discrete = model_from_json(j["discrete"], field + ".discrete");
  if (!c.discrete.is_discrete()) throw JsonError(field + ".discrete: must be a discrete model");
  if (!c.discrete.is_siso()) throw JsonError(field + ".discrete: must be SISO (error -> command)");
  if (j.contains("continuous") && !j["continuous"].is_null()) {
    c.continuous = model_from_json(j["continuous"], field + ".continuous");
    if (c.continuous->is_discrete())
      throw JsonError(field + ".continuous: must be a continuous model");
    if (!c.continuous->is_siso()) throw JsonError(field + ".continuous: must be SISO");
  }
  if (j.contains("design") && !j["design"].is_null())
    c.design = design_from_json(j["design"], field + ".design");
  if (j.contains("limits") && !j["limits"].is_null()) {
    c.limits.u_min = number_from_json(j["limits"], "u_min", field + ".limits");
    c.limits.u_max = number_from_json(j["limits"], "u_max", field + ".limits");
    if (!(c.limits.u_min < c.limits.u_max))
      throw JsonError(field + ".limits: u_min must be below u_max");
  }
  return c;
}

json loop_analysis_to_json(const control::LoopAnalysis& a) {
  json poles = json::array();
  for (const auto& p : a.closed_loop_poles) poles.push_back(json::array({p.real(), p.imag()}));
  json out = {{"stable", a.stable},
              {"closed_loop_poles", std::move(poles)},
              {"gain_margin", finite_or_null(a.gain_margin)},
              {"gain_margin_db", finite_or_null(a.gain_margin_db)},
              {"phase_crossover_rad_s", finite_or_null(a.phase_crossover_rad_s)},
              {"lower_gain_margin", a.lower_gain_margin},
              {"phase_margin_deg", finite_or_null(a.phase_margin_deg)},
              {"gain_crossover_rad_s", finite_or_null(a.gain_crossover_rad_s)},
              {"delay_margin_s", finite_or_null(a.delay_margin_s)}};
  // Only when there is one, so that every other analysis reads as before.
  if (!a.margins_absent_reason.empty()) out["margins_absent_reason"] = a.margins_absent_reason;
  return out;
}

json step_metrics_to_json(const control::StepMetrics& m) {
  return {
      {"overshoot_deg", m.overshoot_deg},
      {"overshoot_percent", m.overshoot_percent},
      {"rise_time_10_90_s", finite_or_null(m.rise_time_s)},
      {"t10_s", finite_or_null(m.t10)},
      {"t90_s", finite_or_null(m.t90)},
      {"settling_time_s", finite_or_null(m.settling_time_s)},
      {"settled", m.settled},
      {"settling_band_deg", m.band_deg},
      {"final_value_deg", m.final_value_deg},
      {"peak_deg", m.peak_deg},
      {"effort",
       {{"window_s", m.effort_window_s},
        {"u_ss", m.u_ss},
        {"e_abs", m.e_abs},
        {"e_sq", m.e_sq},
        {"u_rms", m.u_rms},
        {"u_dev_rms", m.u_dev_rms},
        {"u_peak", m.u_peak},
        {"total_variation", m.total_variation},
        {"int_abs_u", m.int_abs_u},
        {"int_sq_u", m.int_sq_u}}},
      {"definitions",
       {{"overshoot_deg", "max(0, max sign(dy) (y - y_final)) after the step"},
        {"rise_time_10_90_s",
         "t90 - t10, first crossings of 10 % and 90 % of the step, interpolated"},
        {"settling_time_s",
         "last exit from |y - y_final| <= band, interpolated; null if not settled"},
        {"e_abs", "sum |u_k - u_ss| T over the window"},
        {"e_sq", "sum (u_k - u_ss)^2 T over the window"},
        {"u_rms", "sqrt(mean u_k^2) over the window"},
        {"u_dev_rms", "sqrt(mean (u_k - u_ss)^2) over the window"},
        {"u_peak", "max |u_k - u_ref| over the window"},
        {"total_variation", "sum |u_k - u_{k-1}| over the window"},
        {"int_abs_u", "integral |u - u_ref| dt over the window (trapezoid)"},
        {"int_sq_u", "integral (u - u_ref)^2 dt over the window (trapezoid)"}}},
  };
}

}  // namespace vvt::api
