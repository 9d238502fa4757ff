// identify()'s refinement stage: the closed-loop output-error fit of the realized plant and the
// uncertainty of the refined one.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "identify_stages.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/output_error_refinement.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/lti/interconnect.hpp"
#include "vvt/lti/reduction.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::ident::identify_stages {

namespace {

constexpr int kUncertaintyPoints = 100;  // the Model JSON's band: 0.1-20 Hz, log-spaced
constexpr double kUncertaintyLowHz = 0.1;
constexpr double kUncertaintyHighHz = 20.0;

// A balanced realization of a refined transfer function: the companion form of a 4th-order plant
// has coefficients up to 1e7 and makes the design's Riccati equations fail; the balanced one is
// the same map in well-scaled states (the companion form if balancing is impossible).
lti::StateSpace balanced_realization(const lti::TransferFunction& tf) {
  const lti::StateSpace companion = lti::to_state_space(tf);
  try {
    return lti::balanced_truncation(companion, static_cast<int>(companion.order())).reduced;
  } catch (const NumericalError&) {
    return companion;
  } catch (const InvalidArgument&) {
    return companion;
  }
}

RefinementReport report_of(const OutputErrorFit& f) {
  RefinementReport rep;
  rep.method = IdentifyRefinement::oe;
  rep.status = f.status;
  rep.applied = f.converged();
  rep.reason = f.reason;
  rep.iterations = f.iterations;
  rep.evaluations = f.evaluations;
  rep.samples = f.samples;
  rep.initial_cost = f.initial_cost;
  rep.final_cost = f.final_cost;
  rep.cost_reduction = f.cost_reduction();
  rep.jacobian_condition = f.jacobian_condition;
  return rep;
}

// count points from lo to hi (Hz), log-spaced, both ends included.
std::vector<double> log_spaced_hz(double lo, double hi, int count) {
  std::vector<double> f_hz;
  for (int i = 0; i < count; ++i) {
    f_hz.push_back(lo * std::pow(hi / lo, static_cast<double>(i) / (count - 1)));
  }
  return f_hz;
}

PredictedAccuracy accuracy_of(const OutputErrorFit& f, double level) {
  PredictedAccuracy a;
  a.level = level;
  const FrequencyBand b =
      frequency_response_band(f, log_spaced_hz(a.f_lo_hz, a.f_hi_hz, 40), level);
  for (std::size_t i = 0; i < b.f_hz.size(); ++i) {
    const double dm = 0.5 * (b.mag_hi[i] - b.mag_lo[i]) / b.mag[i];
    const double dp = 0.5 * (b.phase_hi_deg[i] - b.phase_lo_deg[i]) * std::numbers::pi / 180.0;
    const double w = std::hypot(dm, dp);
    if (w > a.max_relative_half_width) {
      a.max_relative_half_width = w;
      a.at_hz = b.f_hz[i];
    }
  }
  return a;
}

IdentifyUncertainty uncertainty_of(const OutputErrorFit& f, double level) {
  IdentifyUncertainty un;
  un.level = level;
  un.method = "delta";
  un.bode = frequency_response_band(
      f, log_spaced_hz(kUncertaintyLowHz, kUncertaintyHighHz, kUncertaintyPoints), level);
  un.parameter_names = f.parameter_names;
  un.parameters = f.parameters;
  un.parameter_covariance = f.covariance;
  return un;
}

}  // namespace

std::optional<lti::StateSpace> refine(const MultirateRecord& record, const IdentifyOptions& o,
                                      const Plan& plan,
                                      const std::optional<std::string>& no_zoh_equivalent,
                                      IdentificationResult& result) {
  if (o.refine != IdentifyRefinement::oe) return std::nullopt;
  if (plan.disturbance_mode_kept) {
    RefinementReport rep;
    rep.method = o.refine;
    rep.status = OutputErrorStatus::skipped;
    rep.reason =
        "a data-covariance model keeps the residual's resonance, a disturbance mode the reference "
        "does not excite; remove it (remove_mode_hz) to refine the plant";
    result.refinement = rep;
    return std::nullopt;
  }
  OutputErrorOptions ro = o.refinement;
  ro.reference_nominal = plan.nominal;
  ro.first_tick = plan.settle;
  const OutputErrorFit f = refine_output_error(result.open_loop_continuous, record, o.kp, ro);
  result.refinement = report_of(f);
  if (!f.converged()) {
    if (no_zoh_equivalent) {
      throw NumericalError(*no_zoh_equivalent +
                           "; the output-error refinement from its Tustin equivalent did not "
                           "converge either (" +
                           to_string(f.status) + ": " + f.reason + ")");
    }
    result.warnings.push_back({IdentifyWarningCode::refinement_failed,
                               std::string("output-error refinement ") + to_string(f.status) +
                                   ": " + f.reason + "; the q-Markov Cover model is returned"});
    return std::nullopt;
  }
  const lti::StateSpace refined = balanced_realization(f.plant);
  const lti::StateSpace k = lti::static_gain(Eigen::MatrixXd::Constant(1, 1, o.kp), plan.period_s);
  result.open_loop_tf = f.plant;
  result.open_loop_continuous = refined;
  result.open_loop = lti::c2d(refined, plan.period_s);
  if (!o.remove_mode_hz) result.open_loop_full = result.open_loop;
  result.closed_loop = lti::unity_feedback_loop(k, result.open_loop);
  // model_markov describes the model returned: the refined plant's (direct; with a removed mode
  // open_loop_full stays the cover's) or its time-invariant closed loop's (indirect).
  set_model_markov(
      o.method == IdentifyMethod::indirect ? result.closed_loop : result.open_loop_full, result);
  result.output_offset = f.output_offset;
  result.fit.max_pole_magnitude = lti::spectral_bound(result.open_loop);
  result.diagnostics.accuracy = accuracy_of(f, o.uncertainty_level);
  if (o.uncertainty) result.uncertainty = uncertainty_of(f, o.uncertainty_level);
  return refined;
}

}  // namespace vvt::ident::identify_stages
