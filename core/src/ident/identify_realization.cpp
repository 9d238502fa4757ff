// identify()'s estimation stages: the fast-rate Markov parameters, then the q-Markov Cover
// realization and the open-loop plant it gives.
#include <algorithm>
#include <string>

#include "identify_stages.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/closed_loop_conversion.hpp"
#include "vvt/ident/qmarkov_cover.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/lti/interconnect.hpp"
#include "vvt/lti/reduction.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::ident::identify_stages {

namespace {

constexpr double kWarnCondition = 1e4;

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

// The cover's data matrix: the Markov part, plus with covariance data the resonance of the
// residual the excitation does not explain (residual_resonance.hpp).
Eigen::MatrixXd data_matrix(const MultirateRecord& record, const IdentifyOptions& o,
                            const Plan& plan, const Eigen::VectorXd& x, IdentificationResult& r) {
  const Eigen::VectorXd& h = r.markov;
  if (o.covariance != IdentifyCovariance::data) return hankel_data_matrix(h, plan.q);
  const std::vector<Eigen::Index> rows = steady_rows(plan);
  if (rows.size() < 8) throw DataError("too few samples after the transient for data covariances");
  const OutputInstants steady = subset(plan.instants, rows);
  const Eigen::VectorXd residual = steady.y - predict_from_markov(x, h, steady) -
                                   Eigen::VectorXd::Constant(steady.y.size(), r.output_offset);
  const double slow_period = (record.y_time(rows.back()) - record.y_time(rows.front())) /
                             static_cast<double>(rows.size() - 1);
  r.residual_resonance = fit_residual_resonance(residual, slow_period, plan.period_s, o.resonance);
  const double w = (x.array() - x.mean()).square().mean();  // input intensity of the realized map
  return hankel_data_matrix(h, plan.q, w) + resonance_data_matrix(r.residual_resonance, plan.q);
}

}  // namespace

void estimate_markov(const MultirateRecord& record, const IdentifyOptions& o, const Plan& plan,
                     IdentificationResult& result) {
  LeastSquaresOptions ls;
  ls.first_lag = 1;  // strictly proper maps at the tick grid: h_0 = 0
  ls.lags = plan.lags - 1;
  ls.drift = o.drift;
  ls.first_sample = plan.settle;
  // Least squares with the constant column, at every rate ratio and record length: the
  // operating point is estimated with the response, never assumed or measured separately (it
  // cancels from the plain correlations only for odd N over whole multiples of 2m samples;
  // elsewhere assuming y_op = 0 returned plants 50-140 % wrong at a 14 deg nominal, issue 14).
  // Over whole m-blocks of a coprime stride this is the closed form of exact_correlation_fit.
  const bool indirect = o.method == IdentifyMethod::indirect;
  const MarkovFit fit = indirect
                            ? least_squares_markov(plan.e, plan.instants, ls)
                            : instrumental_variable_markov(record.u, plan.e, plan.instants, ls);
  result.markov = fit.h;
  result.output_offset = fit.offset;
  result.fit.estimator = indirect ? "least-squares" : "iv-least-squares";
  result.fit.estimator_condition = fit.condition;
  result.fit.estimator_solver = fit.solver;
  if (indirect && plan.ratio > 1.0 + 1e-9) {
    result.warnings.push_back(
        {IdentifyWarningCode::indirect_periodic_loop,
         "indirect method at " + std::to_string(plan.ratio) +
             " ticks per measurement: the loop acts on the held slow measurement, so it is "
             "periodic and the closed-to-open-loop conversion is biased; prefer --method direct"});
  }
  if (result.fit.estimator_condition > kWarnCondition) {
    result.warnings.push_back({IdentifyWarningCode::ill_conditioned_estimator,
                               "Markov estimator condition estimate " +
                                   std::to_string(result.fit.estimator_condition) +
                                   ": the input excites the lags poorly"});
  }
}

void set_model_markov(const lti::StateSpace& map, IdentificationResult& result) {
  const Eigen::VectorXd& h = result.markov;
  const auto mp = lti::markov_parameters(map, static_cast<int>(h.size()));
  result.model_markov.resize(static_cast<Eigen::Index>(mp.size()));
  for (size_t i = 0; i < mp.size(); ++i) {
    result.model_markov(static_cast<Eigen::Index>(i)) = mp[i](0, 0);
  }
  result.fit.markov_nrmse = (result.model_markov - h).norm() / std::max(h.norm(), 1e-300);
}

std::optional<std::string> realize(const MultirateRecord& record, const IdentifyOptions& o,
                                   const Plan& plan, IdentificationResult& result) {
  const double T = plan.period_s;
  const Eigen::VectorXd& h = result.markov;
  CoverOptions cover;
  cover.q = plan.q;
  cover.order = o.order;
  cover.max_auto_order = o.max_auto_order;
  cover.strictly_proper = true;
  cover.refine = true;
  cover.ts = T;
  // The regressor of the realized map: the PRBS excitation (indirect) or the fast input (direct).
  const Eigen::VectorXd& x = o.method == IdentifyMethod::indirect ? plan.e : record.u;
  result.covariance = o.covariance;
  const Eigen::MatrixXd dq = data_matrix(record, o, plan, x, result);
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

  if (o.method == IdentifyMethod::indirect) {
    result.closed_loop = realized.model;
    result.open_loop_full = open_loop_from_closed_loop(realized.model, o.kp);
  } else {
    result.open_loop_full = realized.model;
    const lti::StateSpace k = lti::static_gain(Eigen::MatrixXd::Constant(1, 1, o.kp), T);
    result.closed_loop = lti::unity_feedback_loop(k, realized.model);
  }
  set_model_markov(realized.model, result);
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
    if (o.refine != IdentifyRefinement::oe || plan.disturbance_mode_kept) throw;
    no_zoh_equivalent = no_zoh.what();
    result.open_loop_continuous = lti::d2c(result.open_loop, lti::Discretization::tustin);
  }
  result.open_loop_tf = lti::to_transfer_function(result.open_loop_continuous);
  return no_zoh_equivalent;
}

}  // namespace vvt::ident::identify_stages
