#include "job_params.hpp"

#include <stdexcept>

#include "comparison_report.hpp"
#include "json_input.hpp"
#include "limits_input.hpp"
#include "problem.hpp"
#include "vvt/api/loop_report.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/identify.hpp"

namespace vvt::server {

using nlohmann::json;

// params of an identify job -> IdentifyOptions; kp defaults to the experiment's "# kp:".
ident::IdentifyOptions identify_options(const json& params, std::optional<double> metadata_kp,
                                        bool check_only) {
  ObjectReader in(params, "params");
  ident::IdentifyOptions o;
  if (auto method = in.optional_string("method", 20)) {
    if (*method != "indirect" && *method != "direct") {
      throw unprocessable("params.method must be indirect or direct", "params.method");
    }
    o.method = ident::identify_method_from_string(*method);
  }
  if (auto covariance = in.optional_string("covariance", 20)) {
    if (*covariance != "markov" && *covariance != "data") {
      throw unprocessable("params.covariance must be markov or data", "params.covariance");
    }
    o.covariance = ident::identify_covariance_from_string(*covariance);
  }
  if (auto q = in.optional_integer("markov")) {
    if (*q < 0 || *q > 10000)
      throw unprocessable("params.markov must be in [0, 10000]", "params.markov");
    o.markov_count = static_cast<int>(*q);
  }
  if (const json* order = in.optional_value("order")) {
    if (order->is_string() && order->get<std::string>() == "auto") {
      o.order = 0;
    } else {
      auto n = in.optional_integer("order");
      if (*n < 0 || *n > 200)
        throw unprocessable("params.order must be in [0, 200]", "params.order");
      o.order = static_cast<int>(*n);
    }
  }
  if (auto m = in.optional_integer("max_auto_order")) {
    if (*m < 1 || *m > 200) {
      throw unprocessable("params.max_auto_order must be in [1, 200]", "params.max_auto_order");
    }
    o.max_auto_order = static_cast<int>(*m);
  }
  // As vvtctl identify: params.kp, else the experiment's "# kp:" line, else the job fails.
  auto kp = in.optional_number("kp");
  if (kp && *kp == 0) throw unprocessable("params.kp must be nonzero", "params.kp");
  if (kp) {
    o.kp = *kp;
  } else if (metadata_kp) {
    o.kp = *metadata_kp;
  } else if (!check_only) {
    throw DataError("loop gain unknown: pass params.kp or add a '# kp: <V/deg>' metadata line");
  }
  if (auto f = in.optional_number("remove_mode_hz")) {
    if (*f <= 0)
      throw unprocessable("params.remove_mode_hz must be positive", "params.remove_mode_hz");
    o.remove_mode_hz = *f;
  }
  if (auto r = in.optional_number("reference_nominal")) o.reference_nominal = *r;
  if (auto s = in.optional_number("settle_s")) {
    if (*s < 0) throw unprocessable("params.settle_s must not be negative", "params.settle_s");
    o.settle_s = *s;
  }
  if (auto l = in.optional_integer("impulse_length")) {
    if (*l < 0 || *l > 100000) {
      throw unprocessable("params.impulse_length must be in [0, 100000]", "params.impulse_length");
    }
    o.impulse_length = static_cast<int>(*l);
  }
  if (auto d = in.optional_bool("drift")) o.drift = *d;
  if (auto refine = in.optional_string("refine", 20)) {
    if (*refine != "none" && *refine != "oe") {
      throw unprocessable("params.refine must be none or oe", "params.refine");
    }
    o.refine = ident::identify_refinement_from_string(*refine);
  }
  if (auto u = in.optional_bool("uncertainty")) o.uncertainty = *u;
  if (o.uncertainty && o.refine != ident::IdentifyRefinement::oe) {
    throw unprocessable("params.uncertainty needs params.refine oe (the band is the refinement's)",
                        "params.uncertainty");
  }
  if (o.uncertainty && o.covariance == ident::IdentifyCovariance::data && !o.remove_mode_hz) {
    throw unprocessable(
        "params.uncertainty needs a refined plant: with covariance data, params.remove_mode_hz",
        "params.uncertainty");
  }
  in.done();
  return o;
}

namespace {
double positive(ObjectReader& in, const char* key, double fallback) {
  auto v = in.optional_number(key);
  if (v && *v <= 0) throw unprocessable(in.field(key) + " must be positive", in.field(key));
  return v.value_or(fallback);
}
}  // namespace

// params of a design job: variant pi | single | integrator | dual_input (occ, occ_integrator,
// occ_dual_input accepted as the Controller JSON kinds), wp, v, r[], ybar | q, bench_ts, alpha,
// max_iterations, limits; pi: kp, ki.
DesignParams design_params(const json& params) {
  ObjectReader in(params, "params");
  DesignParams d;
  std::string variant = in.optional_string("variant", 30).value_or("dual_input");
  if (variant == "occ") variant = "single";
  if (variant == "occ_integrator") variant = "integrator";
  if (variant == "occ_dual_input") variant = "dual_input";
  d.occ.bench_ts = positive(in, "bench_ts", 0.005);
  if (auto domain = in.optional_string("domain", 20)) {
    try {
      d.domain = api::design_domain_from_string(*domain);
    } catch (const InvalidArgument&) {
      throw unprocessable("params.domain must be continuous or discrete", "params.domain");
    }
  }
  d.occ.limits = read_limits(in);
  if (variant == "pi") {
    d.pi = true;
    d.kp = in.optional_number("kp").value_or(d.kp);
    d.ki = in.optional_number("ki").value_or(d.ki);
    in.done();
    return d;
  }
  if (variant != "single" && variant != "integrator" && variant != "dual_input") {
    throw unprocessable("params.variant must be pi, single, integrator or dual_input",
                        "params.variant");
  }
  d.occ.variant = control::occ_variant_from_string(variant);
  d.occ.wp = positive(in, "wp", d.occ.wp);
  d.occ.v = positive(in, "v", d.occ.v);
  if (in.has("r")) {
    const auto r = in.required_number_array("r");
    const size_t expected = variant == "dual_input" ? 2 : 1;
    if (r.size() != expected) {
      throw unprocessable("params.r needs " + std::to_string(expected) + " entries for " + variant,
                          "params.r");
    }
    for (double x : r) {
      if (!(x > 0)) throw unprocessable("params.r entries must be positive", "params.r");
    }
    d.occ.r = Eigen::Map<const Eigen::VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  }
  if (in.has("ybar")) d.occ.ybar = positive(in, "ybar", 1.0);
  if (in.has("q")) d.occ.q = positive(in, "q", 1.0);
  if (d.occ.ybar && d.occ.q)
    throw unprocessable("give params.ybar or params.q, not both", "params.q");
  if (!d.occ.ybar && !d.occ.q)
    throw bad_request("params.ybar (or params.q) is required", "params.ybar");
  d.occ.options.alpha = positive(in, "alpha", d.occ.options.alpha);
  if (auto update = in.optional_string("update", 20)) {
    if (*update != "fixed" && *update != "secant")
      throw unprocessable("params.update must be fixed or secant", "params.update");
    d.occ.options.update = vvt::control::occ_update_from_string(*update);
  }
  if (auto m = in.optional_integer("max_iterations")) {
    if (*m < 1 || *m > 100000) {
      throw unprocessable("params.max_iterations must be in [1, 100000]", "params.max_iterations");
    }
    d.occ.options.max_iterations = static_cast<int>(*m);
  }
  in.done();
  return d;
}

// params of an analyze job, as the options of vvtctl analyze: step, duration, band, sampled,
// ratio, quant, u0, umin, umax.
api::LoopReportOptions analyze_params(const json& params) {
  ObjectReader in(params, "params");
  api::LoopReportOptions o;
  if (auto v = in.optional_number("step")) {
    if (*v == 0) throw unprocessable("params.step must not be 0", "params.step");
    o.step_deg = *v;
  }
  o.duration_s = positive(in, "duration", o.duration_s);
  if (o.duration_s > 600)
    throw unprocessable("params.duration must be at most 600 s", "params.duration");
  o.band_deg = positive(in, "band", o.band_deg);
  if (auto v = in.optional_bool("sampled")) o.sampled = *v;
  if (auto v = in.optional_bool("trajectory")) o.trajectory = *v;
  if (auto v = in.optional_integer("ratio")) {
    if (*v < 1 || *v > 1000)
      throw unprocessable("params.ratio must be in [1, 1000]", "params.ratio");
    o.ratio = static_cast<int>(*v);
  }
  if (auto v = in.optional_number("quant")) {
    if (*v < 0) throw unprocessable("params.quant must not be negative", "params.quant");
    o.quant_deg = *v;
  }
  if (auto v = in.optional_number("u0")) o.u0 = *v;
  o.u_min = in.optional_number("umin");
  o.u_max = in.optional_number("umax");
  in.done();
  if (!o.sampled &&
      (in.has("ratio") || in.has("quant") || in.has("u0") || in.has("umin") || in.has("umax"))) {
    throw unprocessable("params.ratio, quant, u0, umin and umax need params.sampled = true",
                        "params.sampled");
  }
  return o;
}

void check_job_params(const std::string& kind, const json& params) {
  if (kind == "identify") {
    (void)identify_options(params, std::nullopt, true);
  } else if (kind == "design") {
    (void)design_params(params);
  } else if (kind == "analyze") {
    (void)analyze_params(params);
  } else if (kind == "compare") {
    (void)compare_options(params);
  }
}

}  // namespace vvt::server
