#pragma once
// Step-response metrics (algorithms.md §6, the paper's Table 3), every one labelled by its
// definition. Samples (t_k, y_k, u_k); step at t0; output from y_initial to y_final.

#include <limits>
#include <optional>

#include <Eigen/Dense>

namespace vvt::control {

struct StepMetricsOptions {
  double t0 = 0.0;               // step time (s)
  double y_initial = 0.0;        // output before the step (deg)
  double y_final = 1.0;          // target, normally the new reference (deg)
  double band_deg = -1.0;        // settling band (deg); <= 0: 5 % of |y_final - y_initial|
  double effort_window_s = 3.0;  // window after t0 for the effort integrals
  std::optional<double> u_ss;    // steady-state command; default: the last u sample
  double u_reference = 0.0;      // "zero" of the command for int |u| (e.g. the pre-step value)
};

struct StepMetrics {
  double overshoot_deg = 0.0;      // max(0, max_{t >= t0} sigma (y - y_final))
  double overshoot_percent = 0.0;  // 100 overshoot / |y_final - y_initial|
  double t10 = 0.0, t90 = 0.0;     // first crossings of 10 % / 90 % (interpolated), from t0
  double rise_time_s = 0.0;        // t90 - t10 (infinity if 90 % never reached)
  double settling_time_s = 0.0;    // last exit from the band, interpolated (infinity: not settled)
  double band_deg = 0.0;           // band actually used
  bool settled = true;
  double final_value_deg = 0.0;  // last y sample
  double peak_deg = 0.0;         // max sigma y over t >= t0, signed back
  // Control effort over [t0, t0 + effort_window_s]:
  double u_ss = 0.0;             // steady-state command used below
  double e_abs = 0.0;            // sum |u_k - u_ss| T                (rectangle rule)
  double e_sq = 0.0;             // sum (u_k - u_ss)^2 T
  double u_rms = 0.0;            // sqrt(mean u_k^2)
  double u_dev_rms = 0.0;        // sqrt(mean (u_k - u_ss)^2)
  double u_peak = 0.0;           // max |u_k - u_reference|
  double total_variation = 0.0;  // sum |u_k - u_{k-1}|
  double int_abs_u = 0.0;        // integral of |u - u_reference| dt (trapezoid)
  double int_sq_u = 0.0;         // integral of (u - u_reference)^2 dt (trapezoid)
  double effort_window_s = 0.0;
};

// t strictly increasing; y and u the same length as t (u may be empty: effort fields stay 0).
// Throws InvalidArgument on mismatched or non-finite input, or y_final == y_initial.
StepMetrics step_metrics(const Eigen::VectorXd& t, const Eigen::VectorXd& y,
                         const Eigen::VectorXd& u, const StepMetricsOptions& options);

}  // namespace vvt::control
