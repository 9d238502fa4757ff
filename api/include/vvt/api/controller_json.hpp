#pragma once
// Controller JSON (design.md §3) and JSON for loop-analysis results.
//   {"kind": "pi"|"occ"|"occ_integrator"|"occ_dual_input"|"manual",
//    "continuous": <Model JSON> | null, "discrete": <Model JSON at the bench period>,
//    "design": {"variant", "domain", "method", "verdict", "alpha", "r", "wp", "v", "ybar", "q",
//               "y", "u", "cost", "iterations": [{"q", "y", "u"}], "closed_loop_poles": [[re,
//               im]]},
//    "limits": {"u_min": 0, "u_max": 5}}
// Input of the controller: e = r - y (deg); output: command (V) relative to the operating point.
// Infinite metric values (not settled, no crossover) are written as null.

#include <string>

#include <nlohmann/json.hpp>

#include "vvt/api/model_json.hpp"
#include "vvt/control/controller.hpp"
#include "vvt/control/loop_analysis.hpp"
#include "vvt/control/step_metrics.hpp"

namespace vvt::api {

nlohmann::json controller_to_json(const control::Controller& controller);
// Throws JsonError naming the field ("controller.discrete.a[1]: ...").
control::Controller controller_from_json(const nlohmann::json& j,
                                         const std::string& field = "controller");

nlohmann::json loop_analysis_to_json(const control::LoopAnalysis& analysis);
nlohmann::json step_metrics_to_json(const control::StepMetrics& metrics);

}  // namespace vvt::api
