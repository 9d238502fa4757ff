#include "vvt/api/identification_json.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "vvt/api/model_json.hpp"

namespace vvt::api {

// JSON has no infinity: an unbounded gap ratio (exact rank) is written as null (finite_or_null).

namespace {

nlohmann::json residual_test_to_json(const ident::ResidualTest& t) {
  return {{"lags", t.lags},
          {"statistic", finite_or_null(t.statistic)},
          {"threshold", finite_or_null(t.threshold)},
          {"passed", t.passed},
          {"max_abs_correlation", finite_or_null(t.max_abs_correlation)},
          {"correlation_band", finite_or_null(t.correlation_band)}};
}

nlohmann::json unresolved_modes_to_json(const std::vector<ident::UnresolvedMode>& modes) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& m : modes) {
    out.push_back({{"kind", ident::to_string(m.kind)},
                   {"pole", {finite_or_null(m.real_rad_s), finite_or_null(m.imag_rad_s)}},
                   {"frequency_hz", finite_or_null(m.frequency_hz)},
                   {"damping", finite_or_null(m.damping)},
                   {"alias_hz", finite_or_null(m.alias_hz)}});
  }
  return out;
}

nlohmann::json accuracy_to_json(const std::optional<ident::PredictedAccuracy>& a) {
  if (!a) return nullptr;
  return {{"level", a->level},
          {"f_lo_hz", a->f_lo_hz},
          {"f_hi_hz", a->f_hi_hz},
          {"max_relative_half_width", finite_or_null(a->max_relative_half_width)},
          {"at_hz", finite_or_null(a->at_hz)}};
}

}  // namespace

nlohmann::json identification_to_json(const ident::IdentificationResult& r) {
  nlohmann::json j = model_to_json(r.open_loop);
  j["continuous"] = model_to_json(r.open_loop_continuous);
  j["closed_loop"] = model_to_json(r.closed_loop);
  j["markov"] = vector_to_json(r.markov);
  j["model_markov"] = vector_to_json(r.model_markov);
  Eigen::VectorXd singular = r.eigenvalues.cwiseAbs();
  std::sort(singular.data(), singular.data() + singular.size(), std::greater<>());
  j["singular_values"] = vector_to_json(singular);
  j["eigenvalues"] = vector_to_json(r.eigenvalues);
  j["order"] = r.order;
  j["q"] = r.q;
  j["method"] = ident::to_string(r.method);
  j["output_offset"] = r.output_offset;
  j["fit"] = {{"closed_loop_output_nrmse", r.fit.closed_loop_output_nrmse},
              {"markov_nrmse", r.fit.markov_nrmse},
              {"eigenvalue_gap_ratio", finite_or_null(r.fit.eigenvalue_gap_ratio)},
              {"max_pole_magnitude", r.fit.max_pole_magnitude},
              {"estimator", r.fit.estimator},
              {"estimator_condition", finite_or_null(r.fit.estimator_condition)},
              {"estimator_solver", r.fit.estimator_solver}};
  const auto& d = r.diagnostics;
  j["diagnostics"] = {{"confidence", d.confidence},
                      {"estimator_condition", finite_or_null(d.estimator_condition)},
                      {"estimator_solver", d.estimator_solver},
                      {"eigenvalue_gap_ratio", finite_or_null(d.eigenvalue_gap_ratio)},
                      {"pole_radius", finite_or_null(d.pole_radius)},
                      {"closed_loop_pole_radius", finite_or_null(d.closed_loop_pole_radius)},
                      {"measurement_nyquist_hz", finite_or_null(d.measurement_nyquist_hz)},
                      {"unresolved_modes", unresolved_modes_to_json(d.unresolved_modes)},
                      {"accuracy", accuracy_to_json(d.accuracy)},
                      {"residual_samples", d.residual_samples},
                      {"whiteness", residual_test_to_json(d.whiteness)},
                      {"cross_correlation", residual_test_to_json(d.cross_correlation)}};
  j["warnings"] = nlohmann::json::array();
  for (const auto& w : r.warnings) {
    j["warnings"].push_back({{"code", ident::to_string(w.code)}, {"message", w.message}});
  }
  j["covariance"] = ident::to_string(r.covariance);
  if (r.covariance == ident::IdentifyCovariance::data) {
    const auto& res = r.residual_resonance;
    j["residual_resonance"] = res.found ? nlohmann::json{{"frequency_hz", res.frequency_hz},
                                                         {"damping", res.damping},
                                                         {"variance", res.variance}}
                                        : nlohmann::json(nullptr);
  }
  if (r.refinement) {
    const auto& f = *r.refinement;
    j["refinement"] = {{"method", ident::to_string(f.method)},
                       {"status", ident::to_string(f.status)},
                       {"converged", f.status == ident::OutputErrorStatus::converged},
                       {"applied", f.applied},
                       {"reason", f.reason},
                       {"iterations", f.iterations},
                       {"evaluations", f.evaluations},
                       {"samples", f.samples},
                       {"initial_cost", finite_or_null(f.initial_cost)},
                       {"final_cost", finite_or_null(f.final_cost)},
                       {"cost_reduction", finite_or_null(f.cost_reduction)},
                       {"jacobian_condition", finite_or_null(f.jacobian_condition)}};
  }
  if (r.uncertainty) {
    const auto& u = *r.uncertainty;
    auto list = [](const std::vector<double>& v) {
      nlohmann::json a = nlohmann::json::array();
      for (double x : v) a.push_back(finite_or_null(x));
      return a;
    };
    j["uncertainty"] = {{"level", u.level},
                        {"method", u.method},
                        {"bode",
                         {{"f_hz", list(u.bode.f_hz)},
                          {"mag", list(u.bode.mag)},
                          {"mag_lo", list(u.bode.mag_lo)},
                          {"mag_hi", list(u.bode.mag_hi)},
                          {"phase_deg", list(u.bode.phase_deg)},
                          {"phase_lo_deg", list(u.bode.phase_lo_deg)},
                          {"phase_hi_deg", list(u.bode.phase_hi_deg)}}},
                        {"parameter_names", u.parameter_names},
                        {"parameters", vector_to_json(u.parameters)},
                        {"parameter_covariance", matrix_to_json(u.parameter_covariance)}};
  }
  if (r.removed_mode_hz) {
    j["removed_mode_hz"] = *r.removed_mode_hz;
    j["open_loop_full"] = model_to_json(r.open_loop_full);
  }
  return j;
}

}  // namespace vvt::api
