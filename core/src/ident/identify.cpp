#include "vvt/ident/identify.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "vvt/error.hpp"
#include "vvt/ident/closed_loop_conversion.hpp"
#include "vvt/ident/markov_estimation.hpp"
#include "vvt/ident/qmarkov_cover.hpp"
#include "vvt/loop/proportional_loop.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/lti/interconnect.hpp"
#include "vvt/lti/reduction.hpp"
#include "vvt/lti/simulate.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::ident {

const char* to_string(IdentifyMethod method) {
  return method == IdentifyMethod::indirect ? "indirect" : "direct";
}

const char* to_string(IdentifyCovariance covariance) {
  return covariance == IdentifyCovariance::data ? "data" : "markov";
}

const char* to_string(IdentifyRefinement refinement) {
  return refinement == IdentifyRefinement::oe ? "oe" : "none";
}

IdentifyRefinement identify_refinement_from_string(const std::string& text) {
  if (text == "oe") return IdentifyRefinement::oe;
  if (text == "none") return IdentifyRefinement::none;
  throw InvalidArgument("unknown refinement '" + text + "' (none | oe)");
}

const char* to_string(IdentifyWarningCode code) {
  switch (code) {
    case IdentifyWarningCode::indirect_periodic_loop:
      return "indirect_periodic_loop";
    case IdentifyWarningCode::weak_order_gap:
      return "weak_order_gap";
    case IdentifyWarningCode::ill_conditioned_estimator:
      return "ill_conditioned_estimator";
    case IdentifyWarningCode::residual_correlated_with_excitation:
      return "residual_correlated_with_excitation";
    case IdentifyWarningCode::refinement_failed:
      return "refinement_failed";
  }
  return "unknown";
}

IdentifyCovariance identify_covariance_from_string(const std::string& text) {
  if (text == "markov") return IdentifyCovariance::markov;
  if (text == "data") return IdentifyCovariance::data;
  throw InvalidArgument("unknown covariance source '" + text + "' (markov | data)");
}

IdentifyMethod identify_method_from_string(const std::string& text) {
  if (text == "indirect") return IdentifyMethod::indirect;
  if (text == "direct") return IdentifyMethod::direct;
  throw InvalidArgument("unknown identification method '" + text + "' (indirect | direct)");
}

namespace {

constexpr int kMinTicks = 200;
constexpr int kMinOutputSamples = 50;
constexpr double kMaxRateRatio = 50.0;
constexpr double kWarnCondition = 1e4;
constexpr int kUncertaintyPoints = 100;  // the Model JSON's band: 0.1-20 Hz, log-spaced
constexpr double kUncertaintyLowHz = 0.1;
constexpr double kUncertaintyHighHz = 20.0;

double nrmse(const Eigen::VectorXd& reference, const Eigen::VectorXd& estimate) {
  const double spread = (reference.array() - reference.mean()).matrix().norm();
  if (!(spread > 0.0)) return 0.0;
  return (reference - estimate).norm() / spread;
}

// Fast-rate output of a discrete SISO model driven by x, read at the (interpolated) instants.
Eigen::VectorXd model_output_at(const lti::StateSpace& sys, const Eigen::VectorXd& x,
                                const OutputInstants& in, const std::vector<Eigen::Index>& rows) {
  const Eigen::MatrixXd y = lti::simulate(sys, x);
  Eigen::VectorXd out(static_cast<Eigen::Index>(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    const Eigen::Index j = rows[i];
    const Eigen::Index k = in.tick(j);
    const double a = in.frac(j);
    const double next = k + 1 < y.rows() ? y(k + 1, 0) : y(k, 0);
    out(static_cast<Eigen::Index>(i)) = (1.0 - a) * y(k, 0) + a * next;
  }
  return out;
}

// The continuous plant in the bench loop (u = kp (e - y_held), exact hold) at the given rows.
Eigen::VectorXd exact_loop_output_at(const lti::StateSpace& plant, double kp,
                                     const MultirateRecord& record, const Eigen::VectorXd& e,
                                     const std::vector<Eigen::Index>& rows) {
  loop::ProportionalLoop loop(record.y_time, record.input_period_s, record.r.size());
  Eigen::VectorXd y;
  loop.simulate(plant, kp, e, y);
  Eigen::VectorXd out(static_cast<Eigen::Index>(rows.size()));
  for (size_t i = 0; i < rows.size(); ++i) out(static_cast<Eigen::Index>(i)) = y(rows[i]);
  return out;
}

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

OutputInstants subset(const OutputInstants& in, const std::vector<Eigen::Index>& rows) {
  OutputInstants out;
  const auto n = static_cast<Eigen::Index>(rows.size());
  out.tick.resize(n);
  out.frac.resize(n);
  out.y.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index j = rows[static_cast<size_t>(i)];
    out.tick(i) = in.tick(j);
    out.frac(i) = in.frac(j);
    out.y(i) = in.y(j);
  }
  return out;
}

// Output instants after the transient and one impulse length (the FIR prediction is complete).
std::vector<Eigen::Index> steady_rows(const OutputInstants& in, int settle, int lags) {
  std::vector<Eigen::Index> rows;
  for (Eigen::Index j = 0; j < in.tick.size(); ++j) {
    if (in.tick(j) >= std::max(settle, lags)) rows.push_back(j);
  }
  return rows;
}

}  // namespace

IdentificationResult identify(const MultirateRecord& record, const IdentifyOptions& o) {
  validate(record);
  const double T = record.input_period_s;
  const Eigen::Index ticks = record.r.size();
  if (ticks < kMinTicks) {
    throw DataError("too few samples: " + std::to_string(ticks) + " ticks (need at least " +
                    std::to_string(kMinTicks) + ")");
  }
  if (!(std::abs(o.kp) > 0.0) || !std::isfinite(o.kp)) {
    throw InvalidArgument("kp must be a finite nonzero gain (V/deg)");
  }
  if (!(o.test_confidence > 0.0 && o.test_confidence < 1.0) || o.test_lags < 1) {
    throw InvalidArgument("residual tests need a confidence in (0, 1) and at least one lag");
  }
  if (o.uncertainty && o.refine != IdentifyRefinement::oe) {
    throw InvalidArgument("uncertainty needs the output-error refinement (refine = oe)");
  }
  const bool disturbance_mode_kept =
      o.covariance == IdentifyCovariance::data && !o.remove_mode_hz.has_value();
  if (o.uncertainty && disturbance_mode_kept) {
    throw InvalidArgument(
        "uncertainty needs the refined plant: with covariance data, remove the resonance "
        "(remove_mode_hz)");
  }
  if (o.uncertainty && !(o.uncertainty_level > 0.0 && o.uncertainty_level < 1.0)) {
    throw InvalidArgument("uncertainty level must be in (0, 1)");
  }
  // The PRBS excitation: r minus its nominal (midrange: the inverse PRBS takes nominal +- a).
  const double r_max = record.r.maxCoeff(), r_min = record.r.minCoeff();
  const double nominal = o.reference_nominal.value_or(0.5 * (r_max + r_min));
  const Eigen::VectorXd e = record.r.array() - nominal;
  if (!(r_max - r_min > 1e-9 * std::max(1.0, std::abs(r_max)))) {
    throw DataError("no excitation: the reference r is constant (" + std::to_string(r_max) +
                    "), a PRBS on r is needed");
  }
  if (o.method == IdentifyMethod::direct &&
      !(record.u.maxCoeff() - record.u.minCoeff() >
        1e-12 * std::max(1.0, record.u.cwiseAbs().maxCoeff()))) {
    throw DataError("no excitation: the actuator command u is constant");
  }
  const OutputInstants instants = place_on_grid(record.y_time, record.y, T);
  const Eigen::Index ns = record.y.size();
  if (ns < 2) throw DataError("too few samples: fewer than two measurements of y");
  const double ratio =
      (record.y_time(ns - 1) - record.y_time(0)) / (static_cast<double>(ns - 1) * T);
  if (!(ratio >= 1.0 - 1e-9) || ratio > kMaxRateRatio) {
    throw DataError("unusable rate ratio: measurements every " + std::to_string(ratio) +
                    " input periods (need 1 .. " + std::to_string(static_cast<int>(kMaxRateRatio)) +
                    ")");
  }
  if (record.y.size() < kMinOutputSamples) {
    throw DataError("too few samples: " + std::to_string(record.y.size()) +
                    " measurements of y (need at least " + std::to_string(kMinOutputSamples) + ")");
  }
  if ((record.y.array() - record.y.mean()).cwiseAbs().maxCoeff() == 0.0) {
    throw DataError("no excitation: the measured y is constant");
  }

  const int settle = static_cast<int>(std::lround(std::max(0.0, o.settle_s) / T));
  if (!(o.impulse_length_s > 0.0) || !std::isfinite(o.impulse_length_s) || o.markov_per_rate < 1)
    throw InvalidArgument("impulse_length_s must be positive and markov_per_rate at least 1");
  int lags = o.impulse_length > 0 ? o.impulse_length
                                  : static_cast<int>(std::lround(o.impulse_length_s / T));
  // Keep at least 3 usable output samples per estimated parameter.
  const int usable_ticks = static_cast<int>(ticks) - settle;
  const int max_lags = static_cast<int>(std::floor(usable_ticks / (1.0 + 3.0 * ratio)));
  if (o.impulse_length == 0) lags = std::min(lags, max_lags);
  const int nrate = std::max(1, static_cast<int>(std::lround(ratio)));
  int q = o.markov_count > 0 ? o.markov_count : o.markov_per_rate * nrate;
  if (o.markov_count == 0) q = std::min(q, lags / 3);
  if (lags < 10 || q < 2) {
    throw DataError("too few samples: " + std::to_string(usable_ticks) +
                    " usable ticks cannot support an impulse response");
  }
  if (q >= lags) {
    throw InvalidArgument("markov count q = " + std::to_string(q) + " must be below the " +
                          std::to_string(lags) + " estimated Markov parameters");
  }

  IdentificationResult result;
  result.method = o.method;
  result.q = q;
  LeastSquaresOptions ls;
  ls.first_lag = 1;  // strictly proper maps at the tick grid: h_0 = 0
  ls.lags = lags - 1;
  ls.drift = o.drift;
  ls.first_sample = settle;

  // Fast-rate Markov parameters of the map to realize (r -> y closed loop, or u -> y plant).
  Eigen::VectorXd h;
  if (o.method == IdentifyMethod::indirect) {
    // Least squares with the constant column, at every rate ratio and record length: the
    // operating point is estimated with the response, never assumed or measured separately (it
    // cancels from the plain correlations only for odd N over whole multiples of 2m samples;
    // elsewhere assuming y_op = 0 returned plants 50-140 % wrong at a 14 deg nominal, issue 14).
    // Over whole m-blocks of a coprime stride this is the closed form of exact_correlation_fit.
    const MarkovFit fit = least_squares_markov(e, instants, ls);
    h = fit.h;
    result.output_offset = fit.offset;
    result.fit.estimator = "least-squares";
    result.fit.estimator_condition = fit.condition;
    result.fit.estimator_solver = fit.solver;
  } else {
    const MarkovFit fit = instrumental_variable_markov(record.u, e, instants, ls);
    h = fit.h;
    result.output_offset = fit.offset;
    result.fit.estimator = "iv-least-squares";
    result.fit.estimator_condition = fit.condition;
    result.fit.estimator_solver = fit.solver;
  }
  result.markov = h;
  if (o.method == IdentifyMethod::indirect && ratio > 1.0 + 1e-9) {
    result.warnings.push_back(
        {IdentifyWarningCode::indirect_periodic_loop,
         "indirect method at " + std::to_string(ratio) +
             " ticks per measurement: the loop acts on the held slow measurement, so it is "
             "periodic and the closed-to-open-loop conversion is biased; prefer --method direct"});
  }
  if (result.fit.estimator_condition > kWarnCondition) {
    result.warnings.push_back({IdentifyWarningCode::ill_conditioned_estimator,
                               "Markov estimator condition estimate " +
                                   std::to_string(result.fit.estimator_condition) +
                                   ": the input excites the lags poorly"});
  }

  CoverOptions cover;
  cover.q = q;
  cover.order = o.order;
  cover.max_auto_order = o.max_auto_order;
  cover.strictly_proper = true;
  cover.refine = true;
  cover.ts = T;
  // The regressor of the realized map: the PRBS excitation (indirect) or the fast input (direct).
  const Eigen::VectorXd& x = o.method == IdentifyMethod::indirect ? e : record.u;
  Eigen::MatrixXd dq;
  result.covariance = o.covariance;
  if (o.covariance == IdentifyCovariance::data) {
    const std::vector<Eigen::Index> rows = steady_rows(instants, settle, lags);
    if (rows.size() < 8)
      throw DataError("too few samples after the transient for data covariances");
    const OutputInstants steady = subset(instants, rows);
    const Eigen::VectorXd residual =
        steady.y - predict_from_markov(x, h, steady) -
        Eigen::VectorXd::Constant(steady.y.size(), result.output_offset);
    const double slow_period = (record.y_time(rows.back()) - record.y_time(rows.front())) /
                               static_cast<double>(rows.size() - 1);
    result.residual_resonance = fit_residual_resonance(residual, slow_period, T, o.resonance);
    const double mean = x.mean();
    const double w = (x.array() - mean).square().mean();  // input intensity of the realized map
    dq = hankel_data_matrix(h, q, w) + resonance_data_matrix(result.residual_resonance, q);
  } else {
    dq = hankel_data_matrix(h, q);
  }
  const CoverResult realized = q_markov_cover_from_data_matrix(h, dq, cover);
  result.eigenvalues = realized.eigenvalues;
  result.order = realized.order;
  result.fit.eigenvalue_gap_ratio =
      realized.order < realized.eigenvalues.size() && realized.eigenvalues(realized.order) > 0.0
          ? realized.eigenvalues(realized.order - 1) / realized.eigenvalues(realized.order)
          : 0.0;
  if (result.fit.eigenvalue_gap_ratio > 0.0 && result.fit.eigenvalue_gap_ratio < kOrderGapRatio) {
    result.warnings.push_back({IdentifyWarningCode::weak_order_gap,
                               "data-matrix eigenvalue gap lambda_n / lambda_n+1 = " +
                                   std::to_string(result.fit.eigenvalue_gap_ratio) + " at order " +
                                   std::to_string(realized.order) +
                                   ": the order is poorly determined"});
  }

  const lti::StateSpace k = lti::static_gain(Eigen::MatrixXd::Constant(1, 1, o.kp), T);
  if (o.method == IdentifyMethod::indirect) {
    result.closed_loop = realized.model;
    result.open_loop_full = open_loop_from_closed_loop(realized.model, o.kp);
  } else {
    result.open_loop_full = realized.model;
    result.closed_loop = lti::unity_feedback_loop(k, realized.model);
  }
  {
    const auto mp = lti::markov_parameters(realized.model, static_cast<int>(h.size()));
    result.model_markov.resize(static_cast<Eigen::Index>(mp.size()));
    for (size_t i = 0; i < mp.size(); ++i)
      result.model_markov(static_cast<Eigen::Index>(i)) = mp[i](0, 0);
    result.fit.markov_nrmse = (result.model_markov - h).norm() / std::max(h.norm(), 1e-300);
  }
  if (!lti::is_stable(result.open_loop_full)) {
    throw NumericalError("identified open-loop plant is unstable (max |pole| " +
                         std::to_string(lti::spectral_bound(result.open_loop_full)) +
                         "); change q or the order");
  }
  result.open_loop = result.open_loop_full;
  if (o.remove_mode_hz) {
    const lti::ResonanceRemoval removal =
        lti::remove_resonance(result.open_loop_full, *o.remove_mode_hz, true);
    result.open_loop = removal.reduced;
    result.removed_mode_hz = removal.removed_frequency_hz;
  }
  result.fit.max_pole_magnitude = lti::spectral_bound(result.open_loop);
  // A cover model with a pole on the negative real axis (a spurious fast mode) has no ZOH
  // equivalent. The refinement fits the continuous plant on the exact loop from any stable
  // start, so it starts from the Tustin equivalent then; the ZOH error stands unless it converges.
  std::optional<std::string> no_zoh_equivalent;
  try {
    result.open_loop_continuous = lti::d2c(result.open_loop, lti::Discretization::zoh);
  } catch (const NumericalError& no_zoh) {
    if (o.refine != IdentifyRefinement::oe || disturbance_mode_kept) throw;
    no_zoh_equivalent = no_zoh.what();
    result.open_loop_continuous = lti::d2c(result.open_loop, lti::Discretization::tustin);
  }
  result.open_loop_tf = lti::to_transfer_function(result.open_loop_continuous);

  // Closed-loop output-error refinement of the cover's continuous plant (after any removal).
  std::optional<lti::StateSpace> refined;
  if (o.refine == IdentifyRefinement::oe && disturbance_mode_kept) {
    RefinementReport rep;
    rep.method = o.refine;
    rep.status = OutputErrorStatus::skipped;
    rep.reason =
        "a data-covariance model keeps the residual's resonance, a disturbance mode the reference "
        "does not excite; remove it (remove_mode_hz) to refine the plant";
    result.refinement = rep;
  } else if (o.refine == IdentifyRefinement::oe) {
    OutputErrorOptions ro = o.refinement;
    ro.reference_nominal = nominal;
    ro.first_tick = settle;
    const OutputErrorFit f = refine_output_error(result.open_loop_continuous, record, o.kp, ro);
    RefinementReport rep;
    rep.method = o.refine;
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
    result.refinement = rep;
    if (f.converged()) {
      refined = balanced_realization(f.plant);
      result.open_loop_tf = f.plant;
      result.open_loop_continuous = *refined;
      result.open_loop = lti::c2d(*refined, T);
      if (!o.remove_mode_hz) result.open_loop_full = result.open_loop;
      result.closed_loop = lti::unity_feedback_loop(k, result.open_loop);
      result.output_offset = f.output_offset;
      result.fit.max_pole_magnitude = lti::spectral_bound(result.open_loop);
      if (o.uncertainty) {
        IdentifyUncertainty un;
        un.level = o.uncertainty_level;
        un.method = "delta";
        std::vector<double> f_hz;
        for (int i = 0; i < kUncertaintyPoints; ++i) {
          f_hz.push_back(kUncertaintyLowHz *
                         std::pow(kUncertaintyHighHz / kUncertaintyLowHz,
                                  static_cast<double>(i) / (kUncertaintyPoints - 1)));
        }
        un.bode = frequency_response_band(f, f_hz, o.uncertainty_level);
        un.parameter_names = f.parameter_names;
        un.parameters = f.parameters;
        un.parameter_covariance = f.covariance;
        result.uncertainty = un;
      }
    } else if (no_zoh_equivalent) {
      throw NumericalError(*no_zoh_equivalent +
                           "; the output-error refinement from its Tustin equivalent did not "
                           "converge either (" +
                           to_string(f.status) + ": " + f.reason + ")");
    } else {
      result.warnings.push_back({IdentifyWarningCode::refinement_failed,
                                 std::string("output-error refinement ") + to_string(f.status) +
                                     ": " + f.reason + "; the q-Markov Cover model is returned"});
    }
  }

  // Closed-loop output fit: the closed-loop model driven by the excitation, at the output
  // instants after the transient, plus the operating point fitted as their mean difference; its
  // residual is what the residual tests examine.
  IdentifyDiagnostics& dg = result.diagnostics;
  dg.confidence = o.test_confidence;
  dg.estimator_condition = result.fit.estimator_condition;
  dg.estimator_solver = result.fit.estimator_solver;
  dg.eigenvalue_gap_ratio = result.fit.eigenvalue_gap_ratio;
  dg.pole_radius = lti::spectral_bound(result.open_loop_full);
  dg.closed_loop_pole_radius = lti::spectral_bound(result.closed_loop);
  {
    std::vector<Eigen::Index> rows = steady_rows(instants, settle, lags);
    if (rows.size() < 2) rows.clear();
    if (!rows.empty()) {
      // The refined plant in the exact multirate loop; the cover's closed loop (LTI) otherwise.
      Eigen::VectorXd predicted = refined ? exact_loop_output_at(*refined, o.kp, record, e, rows)
                                          : model_output_at(result.closed_loop, e, instants, rows);
      Eigen::VectorXd measured(predicted.size());
      Eigen::VectorXi row_ticks(predicted.size());
      for (size_t i = 0; i < rows.size(); ++i) {
        measured(static_cast<Eigen::Index>(i)) = record.y(rows[i]);
        row_ticks(static_cast<Eigen::Index>(i)) = instants.tick(rows[i]);
      }
      predicted.array() += (measured - predicted).mean();
      result.fit.closed_loop_output_nrmse = nrmse(measured, predicted);
      const Eigen::VectorXd residual = measured - predicted;
      dg.residual_samples = static_cast<int>(residual.size());
      const int test_lags = std::min(o.test_lags, static_cast<int>(residual.size() - 2) / 2);
      if (test_lags >= 1) {
        dg.whiteness = residual_whiteness_test(residual, test_lags, o.test_confidence);
        dg.cross_correlation =
            residual_cross_correlation_test(residual, row_ticks, e, test_lags, o.test_confidence);
        if (!dg.cross_correlation.passed) {
          result.warnings.push_back(
              {IdentifyWarningCode::residual_correlated_with_excitation,
               "closed-loop residual correlated with the excitation: Q = " +
                   std::to_string(dg.cross_correlation.statistic) + " > " +
                   std::to_string(dg.cross_correlation.threshold) + " (chi-square, " +
                   std::to_string(dg.cross_correlation.lags) + " lags, confidence " +
                   std::to_string(o.test_confidence) + "): the model misses part of the response"});
        }
      }
    }
  }
  return result;
}

}  // namespace vvt::ident
