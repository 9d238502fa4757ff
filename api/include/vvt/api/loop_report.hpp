#pragma once
// The loop-analysis report of `vvtctl analyze` and of the server's analyze job (one code path, so
// both give the same JSON for the same model and controller):
//   {"domain": "discrete"|"continuous",
//    "loop": <loop analysis JSON>,                  the linear loop in the model's own domain
//    "step": {"amplitude_deg", "duration_s", "dt_s", "metrics"[, "trajectory"]} | null (unstable),
//    "sampled": {"ts_s", "ratio", "quant_deg", "u0", "limits", "loop", "metrics"[, "trajectory"]}
//               (if requested)}
// A trajectory (if requested) is {"t", "r", "y", "u", "stride"}: every stride-th sample of the
// simulated step, at most kTrajectoryPoints of them plus the last, for plots.
// The linear loop uses the controller's continuous part with a continuous model and its discrete
// part (at the model's period) with a discrete model; "sampled" is the bench loop (executor every
// tick, held and quantised measurement, limits).

#include <optional>

#include <nlohmann/json.hpp>

#include "vvt/control/controller.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::api {

struct LoopReportOptions {
  double step_deg = 20.0;
  double duration_s = 3.0;
  double band_deg = 1.0;
  bool sampled = false;
  int ratio = 4;
  double quant_deg = 1.0;
  double u0 = 2.5;
  std::optional<double> u_min, u_max;  // override the controller's limits (sampled loop)
  bool trajectory = false;             // include the simulated steps' samples
};

inline constexpr int kTrajectoryPoints = 1000;

// Throws InvalidArgument (bad options, non-SISO model, incompatible pair) or NumericalError.
nlohmann::json loop_report(const lti::StateSpace& plant, const control::Controller& controller,
                           const LoopReportOptions& options);

}  // namespace vvt::api
