// identify()'s last stage: how well the final model explains the measured phase, and the residual
// tests a system-identification user expects.
#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "identify_stages.hpp"
#include "vvt/error.hpp"
#include "vvt/loop/proportional_loop.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/simulate.hpp"

namespace vvt::ident {
namespace identify_stages {

namespace {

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

std::string describe(const UnresolvedMode& m, double T, double nyquist_hz) {
  std::ostringstream s;
  if (m.kind == UnresolvedMode::Kind::sub_tick) {
    s << "plant pole " << m.real_rad_s;
    if (m.imag_rad_s != 0.0) s << " +- " << m.imag_rad_s << "i";
    s << " rad/s decays within " << 1.0 / std::hypot(m.real_rad_s, m.imag_rad_s)
      << " s, a fraction of the control period " << T
      << " s: the data cannot determine it; lower the order";
  } else {
    s << "plant mode at " << m.frequency_hz << " Hz (damping " << m.damping
      << ") is above the measurement Nyquist frequency " << nyquist_hz
      << " Hz: the cam-phase samples see it only as its alias at " << m.alias_hz
      << " Hz, where a periodic disturbance (the engine cycle) looks the same; lower the order, "
         "or model the disturbance with covariance data";
  }
  return s.str();
}

void residual_tests(const IdentifyOptions& o, const Plan& plan, const Eigen::VectorXd& residual,
                    const Eigen::VectorXi& row_ticks, IdentificationResult& result) {
  IdentifyDiagnostics& dg = result.diagnostics;
  dg.residual_samples = static_cast<int>(residual.size());
  const int test_lags = std::min(o.test_lags, static_cast<int>(residual.size() - 2) / 2);
  if (test_lags < 1) return;
  dg.whiteness = residual_whiteness_test(residual, test_lags, o.test_confidence);
  dg.cross_correlation =
      residual_cross_correlation_test(residual, row_ticks, plan.e, test_lags, o.test_confidence);
  if (!dg.cross_correlation.passed) {
    result.warnings.push_back({IdentifyWarningCode::residual_correlated_with_excitation,
                               "closed-loop residual correlated with the excitation: Q = " +
                                   std::to_string(dg.cross_correlation.statistic) + " > " +
                                   std::to_string(dg.cross_correlation.threshold) +
                                   " (chi-square, " + std::to_string(dg.cross_correlation.lags) +
                                   " lags, confidence " + std::to_string(o.test_confidence) +
                                   "): the model misses part of the response"});
  }
}

}  // namespace

void diagnose(const MultirateRecord& record, const IdentifyOptions& o, const Plan& plan,
              const std::optional<lti::StateSpace>& refined, IdentificationResult& result) {
  IdentifyDiagnostics& dg = result.diagnostics;
  dg.confidence = o.test_confidence;
  dg.estimator_condition = result.fit.estimator_condition;
  dg.estimator_solver = result.fit.estimator_solver;
  dg.eigenvalue_gap_ratio = result.fit.eigenvalue_gap_ratio;
  dg.pole_radius = lti::spectral_bound(result.open_loop_full);
  dg.closed_loop_pole_radius = lti::spectral_bound(result.closed_loop);
  const double measurement_period_s = plan.ratio * plan.period_s;
  dg.measurement_nyquist_hz = 0.5 / measurement_period_s;
  dg.unresolved_modes =
      unresolved_modes(result.open_loop_continuous, plan.period_s, measurement_period_s);
  for (const UnresolvedMode& m : dg.unresolved_modes) {
    result.warnings.push_back({IdentifyWarningCode::unresolved_mode,
                               describe(m, plan.period_s, dg.measurement_nyquist_hz)});
  }
  const std::vector<Eigen::Index> rows = steady_rows(plan);
  if (rows.size() < 2) return;
  // The closed-loop model driven by the excitation at the output instants after the transient,
  // plus the operating point fitted as their mean difference: the refined plant in the exact
  // multirate loop, the cover's closed loop (LTI) otherwise.
  Eigen::VectorXd predicted =
      refined ? exact_loop_output_at(*refined, o.kp, record, plan.e, rows)
              : model_output_at(result.closed_loop, plan.e, plan.instants, rows);
  Eigen::VectorXd measured(predicted.size());
  Eigen::VectorXi row_ticks(predicted.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    measured(static_cast<Eigen::Index>(i)) = record.y(rows[i]);
    row_ticks(static_cast<Eigen::Index>(i)) = plan.instants.tick(rows[i]);
  }
  predicted.array() += (measured - predicted).mean();
  result.fit.closed_loop_output_nrmse = nrmse(measured, predicted);
  residual_tests(o, plan, measured - predicted, row_ticks, result);
}

}  // namespace identify_stages

std::vector<UnresolvedMode> unresolved_modes(const lti::StateSpace& plant, double T,
                                             double measurement_period_s) {
  if (!(T > 0.0) || !(measurement_period_s > 0.0)) {
    throw InvalidArgument("unresolved modes: the control and measurement periods must be positive");
  }
  if (plant.is_discrete()) throw InvalidArgument("unresolved modes: the plant must be continuous");
  std::vector<UnresolvedMode> out;
  const double nyquist_hz = 0.5 / measurement_period_s;
  const double rate_hz = 1.0 / measurement_period_s;
  for (const std::complex<double>& p : lti::poles(plant)) {
    if (p.imag() < 0.0) continue;  // one per pair
    UnresolvedMode m;
    m.real_rad_s = p.real();
    m.imag_rad_s = p.imag();
    m.frequency_hz = p.imag() / (2.0 * std::numbers::pi);
    m.damping = std::abs(p) > 0.0 ? -p.real() / std::abs(p) : 1.0;
    if (std::abs(p) * T > kSubTickPoleDecay) {
      m.kind = UnresolvedMode::Kind::sub_tick;
    } else if (p.imag() > 0.0 && m.frequency_hz > nyquist_hz && m.damping < kAliasedModeDamping) {
      m.kind = UnresolvedMode::Kind::aliased;
      m.alias_hz = std::abs(m.frequency_hz - rate_hz * std::round(m.frequency_hz / rate_hz));
    } else {
      continue;
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace vvt::ident
