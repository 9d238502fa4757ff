#include <algorithm>
#include <cmath>
#include <string>

#include "identify_stages.hpp"
#include "vvt/error.hpp"

namespace vvt::ident::identify_stages {

namespace {

constexpr int kMinTicks = 200;
constexpr int kMinOutputSamples = 50;
constexpr double kMaxRateRatio = 50.0;

void check_options(const IdentifyOptions& o) {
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
  // Also the level of diagnostics.accuracy, with or without the band.
  if (!(o.uncertainty_level > 0.0 && o.uncertainty_level < 1.0)) {
    throw InvalidArgument("uncertainty level must be in (0, 1)");
  }
  if (!(o.impulse_length_s > 0.0) || !std::isfinite(o.impulse_length_s) || o.markov_per_rate < 1) {
    throw InvalidArgument("impulse_length_s must be positive and markov_per_rate at least 1");
  }
}

}  // namespace

Plan make_plan(const MultirateRecord& record, const IdentifyOptions& o) {
  validate(record);
  Plan p;
  p.period_s = record.input_period_s;
  const double T = p.period_s;
  const Eigen::Index ticks = record.r.size();
  if (ticks < kMinTicks) {
    throw DataError("too few samples: " + std::to_string(ticks) + " ticks (need at least " +
                    std::to_string(kMinTicks) + ")");
  }
  check_options(o);
  p.disturbance_mode_kept =
      o.covariance == IdentifyCovariance::data && !o.remove_mode_hz.has_value();
  // The PRBS excitation: r minus its nominal (midrange: the inverse PRBS takes nominal +- a).
  const double r_max = record.r.maxCoeff(), r_min = record.r.minCoeff();
  p.nominal = o.reference_nominal.value_or(0.5 * (r_max + r_min));
  p.e = record.r.array() - p.nominal;
  if (!(r_max - r_min > 1e-9 * std::max(1.0, std::abs(r_max)))) {
    throw DataError("no excitation: the reference r is constant (" + std::to_string(r_max) +
                    "), a PRBS on r is needed");
  }
  if (o.method == IdentifyMethod::direct &&
      !(record.u.maxCoeff() - record.u.minCoeff() >
        1e-12 * std::max(1.0, record.u.cwiseAbs().maxCoeff()))) {
    throw DataError("no excitation: the actuator command u is constant");
  }
  p.instants = place_on_grid(record.y_time, record.y, T);
  const Eigen::Index ns = record.y.size();
  if (ns < 2) throw DataError("too few samples: fewer than two measurements of y");
  p.ratio = (record.y_time(ns - 1) - record.y_time(0)) / (static_cast<double>(ns - 1) * T);
  if (!(p.ratio >= 1.0 - 1e-9) || p.ratio > kMaxRateRatio) {
    throw DataError("unusable rate ratio: measurements every " + std::to_string(p.ratio) +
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

  p.settle = static_cast<int>(std::lround(std::max(0.0, o.settle_s) / T));
  p.lags = o.impulse_length > 0 ? o.impulse_length
                                : static_cast<int>(std::lround(o.impulse_length_s / T));
  // Keep at least 3 usable output samples per estimated parameter.
  const int usable_ticks = static_cast<int>(ticks) - p.settle;
  const int max_lags = static_cast<int>(std::floor(usable_ticks / (1.0 + 3.0 * p.ratio)));
  if (o.impulse_length == 0) p.lags = std::min(p.lags, max_lags);
  const int nrate = std::max(1, static_cast<int>(std::lround(p.ratio)));
  p.q = o.markov_count > 0 ? o.markov_count : o.markov_per_rate * nrate;
  if (o.markov_count == 0) p.q = std::min(p.q, p.lags / 3);
  if (p.lags < 10 || p.q < 2) {
    throw DataError("too few samples: " + std::to_string(usable_ticks) +
                    " usable ticks cannot support an impulse response");
  }
  if (p.q >= p.lags) {
    throw InvalidArgument("markov count q = " + std::to_string(p.q) + " must be below the " +
                          std::to_string(p.lags) + " estimated Markov parameters");
  }
  return p;
}

std::vector<Eigen::Index> steady_rows(const Plan& plan) {
  std::vector<Eigen::Index> rows;
  const int first = std::max(plan.settle, plan.lags);
  for (Eigen::Index j = 0; j < plan.instants.tick.size(); ++j) {
    if (plan.instants.tick(j) >= first) rows.push_back(j);
  }
  return rows;
}

}  // namespace vvt::ident::identify_stages
