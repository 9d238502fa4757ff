#pragma once
// Helpers for the simulator tests: engine-cycle averaging of the cam measurements and the step
// metrics of algorithms.md §6 computed on that average (the raw 1-deg samples carry the cam-torque
// ripple, so the bench metrics are taken on the cycle mean, as the paper's "within 1 deg" implies).

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include <Eigen/Dense>

#include "vvt/ident/multirate_record.hpp"

namespace vvt::sim::testing {

struct Series {
  std::vector<double> t, y;
};

// Moving mean over `window` consecutive measurements (one engine cycle = 4), stamped at the last.
inline Series cycle_average(const ident::MultirateRecord& record, int window = 4) {
  Series s;
  for (Eigen::Index j = window - 1; j < record.y.size(); ++j) {
    double sum = 0.0;
    for (int i = 0; i < window; ++i) sum += record.y(j - i);
    s.t.push_back(record.y_time(j));
    s.y.push_back(sum / window);
  }
  return s;
}

struct StepMetrics {
  double overshoot_deg = 0.0;
  double settling_s = 0.0;  // last exit from the band (inf if not settled by t1)
  double rise_s = 0.0;      // 10-90 %
};

// Step from y_initial to y_final at t0, evaluated on [t0, t1).
inline StepMetrics step_metrics(const Series& s, double t0, double t1, double y_initial,
                                double y_final, double band_deg) {
  StepMetrics m;
  const double delta = y_final - y_initial;
  const double sign = delta >= 0.0 ? 1.0 : -1.0;
  double t10 = -1.0, t90 = -1.0, last_exit = t0;
  bool inside_at_end = false;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (s.t[i] < t0 || s.t[i] >= t1) continue;
    const double progress = sign * (s.y[i] - y_initial);
    m.overshoot_deg = std::max(m.overshoot_deg, sign * (s.y[i] - y_final));
    if (t10 < 0.0 && progress >= 0.1 * std::abs(delta)) t10 = s.t[i];
    if (t90 < 0.0 && progress >= 0.9 * std::abs(delta)) t90 = s.t[i];
    inside_at_end = std::abs(s.y[i] - y_final) <= band_deg;
    if (!inside_at_end) last_exit = s.t[i];
  }
  m.settling_s = inside_at_end ? last_exit - t0 : INFINITY;
  m.rise_s = (t10 >= 0.0 && t90 >= 0.0) ? t90 - t10 : INFINITY;
  return m;
}

// Frequency (Hz) of the largest periodogram bin (DC excluded) of uniformly spaced samples.
inline double spectral_peak_hz(const std::vector<double>& y, double sample_period_s) {
  const std::size_t n = y.size();
  double mean = 0.0;
  for (double v : y) mean += v;
  mean /= static_cast<double>(n);
  double best = -1.0, best_hz = 0.0;
  for (std::size_t k = 1; k < n / 2; ++k) {
    std::complex<double> sum = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      sum += (y[j] - mean) * std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(k * j) /
                                                 static_cast<double>(n));
    }
    if (std::abs(sum) > best) {
      best = std::abs(sum);
      best_hz = static_cast<double>(k) / (static_cast<double>(n) * sample_period_s);
    }
  }
  return best_hz;
}

}  // namespace vvt::sim::testing
