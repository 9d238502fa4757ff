#include "vvt/control/step_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vvt/error.hpp"
#include "vvt/numeric_constants.hpp"

namespace vvt::control {

namespace {

// Time at which s(t) (piecewise linear between samples k-1, k) reaches `level`, s(k-1) < level <=
// s(k).
double interpolate(double t0, double s0, double t1, double s1, double level) {
  if (s1 == s0) return t1;
  return t0 + (level - s0) * (t1 - t0) / (s1 - s0);
}
}  // namespace

StepMetrics step_metrics(const Eigen::VectorXd& t, const Eigen::VectorXd& y,
                         const Eigen::VectorXd& u, const StepMetricsOptions& o) {
  const Eigen::Index n = t.size();
  if (n < 2) throw InvalidArgument("step metrics need at least 2 samples");
  if (y.size() != n)
    throw InvalidArgument("step metrics: y has " + std::to_string(y.size()) + " samples, t has " +
                          std::to_string(n));
  if (u.size() != 0 && u.size() != n)
    throw InvalidArgument("step metrics: u has " + std::to_string(u.size()) + " samples, t has " +
                          std::to_string(n));
  if (!t.allFinite() || !y.allFinite() || !u.allFinite())
    throw InvalidArgument("step metrics: non-finite samples");
  for (Eigen::Index k = 1; k < n; ++k) {
    if (!(t(k) > t(k - 1))) throw InvalidArgument("step metrics: time must be strictly increasing");
  }
  const double delta = o.y_final - o.y_initial;
  if (!std::isfinite(delta) || delta == 0.0)
    throw InvalidArgument("step metrics: y_final must differ from y_initial");
  const double sigma = delta > 0 ? 1.0 : -1.0;
  const double mag = std::abs(delta);

  StepMetrics m;
  m.band_deg = o.band_deg > 0.0 ? o.band_deg : 0.05 * mag;
  m.final_value_deg = y(n - 1);
  Eigen::Index first = 0;
  while (first < n && t(first) < o.t0) ++first;
  if (first >= n) throw InvalidArgument("step metrics: no samples after the step time");

  // Overshoot and peak.
  double peak = -kInf;
  for (Eigen::Index k = first; k < n; ++k) peak = std::max(peak, sigma * y(k));
  m.peak_deg = sigma * peak;
  m.overshoot_deg = std::max(0.0, peak - sigma * o.y_final);
  m.overshoot_percent = 100.0 * m.overshoot_deg / mag;

  // Rise time: first crossings of 10 % and 90 % of the way from y_initial.
  auto crossing = [&](double fraction) {
    const double level = fraction * mag;
    for (Eigen::Index k = first; k < n; ++k) {
      const double s = sigma * (y(k) - o.y_initial);
      if (s >= level) {
        if (k == first) return t(k) - o.t0;
        return interpolate(t(k - 1), sigma * (y(k - 1) - o.y_initial), t(k), s, level) - o.t0;
      }
    }
    return kInf;
  };
  m.t10 = crossing(0.1);
  m.t90 = crossing(0.9);
  m.rise_time_s = std::isfinite(m.t90) ? m.t90 - m.t10 : kInf;

  // Settling: last exit from the band around y_final.
  auto outside = [&](Eigen::Index k) { return std::abs(y(k) - o.y_final) > m.band_deg; };
  if (outside(n - 1)) {
    m.settled = false;
    m.settling_time_s = kInf;
  } else {
    Eigen::Index last_out = -1;
    for (Eigen::Index k = n - 1; k >= first; --k) {
      if (outside(k)) {
        last_out = k;
        break;
      }
    }
    if (last_out < 0) {
      m.settling_time_s = 0.0;
    } else {
      // Interpolate |y - y_final| between last_out (outside) and last_out + 1 (inside) to the band.
      const double e0 = std::abs(y(last_out) - o.y_final),
                   e1 = std::abs(y(last_out + 1) - o.y_final);
      const double tc =
          t(last_out) + (e0 - m.band_deg) * (t(last_out + 1) - t(last_out)) / (e0 - e1);
      m.settling_time_s = tc - o.t0;
    }
  }

  // Effort over the window.
  m.effort_window_s = o.effort_window_s;
  if (u.size() == n) {
    m.u_ss = o.u_ss.value_or(u(n - 1));
    const double t_end = o.t0 + o.effort_window_s;
    double sum_sq = 0.0, sum_dev_sq = 0.0;
    int count = 0;
    for (Eigen::Index k = first; k < n && t(k) <= t_end + 1e-12; ++k) {
      const double dt = k + 1 < n ? t(k + 1) - t(k) : t(k) - t(k - 1);
      const double dev = u(k) - m.u_ss;
      m.e_abs += std::abs(dev) * dt;
      m.e_sq += dev * dev * dt;
      sum_sq += u(k) * u(k);
      sum_dev_sq += dev * dev;
      m.u_peak = std::max(m.u_peak, std::abs(u(k) - o.u_reference));
      if (k > first) {
        m.total_variation += std::abs(u(k) - u(k - 1));
        const double a0 = u(k - 1) - o.u_reference, a1 = u(k) - o.u_reference;
        const double h = t(k) - t(k - 1);
        m.int_abs_u += 0.5 * (std::abs(a0) + std::abs(a1)) * h;
        m.int_sq_u += 0.5 * (a0 * a0 + a1 * a1) * h;
      }
      ++count;
    }
    if (count > 0) {
      m.u_rms = std::sqrt(sum_sq / count);
      m.u_dev_rms = std::sqrt(sum_dev_sq / count);
    }
  }
  return m;
}

}  // namespace vvt::control
