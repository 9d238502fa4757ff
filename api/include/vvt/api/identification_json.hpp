#pragma once
// Identification result JSON: the Model JSON (design.md §3) of the discrete open-loop plant, plus
//   "continuous": Model JSON (ZOH d2c), "closed_loop": Model JSON (discrete r -> y),
//   "markov": estimated fast-rate Markov parameters, "model_markov": the model's,
//   "singular_values": |eigenvalues| of the data matrix (descending; the order-selection values),
//   "eigenvalues": the signed eigenvalues, "order", "q", "method", "output_offset",
//   "fit": {"closed_loop_output_nrmse", "markov_nrmse", "eigenvalue_gap_ratio",
//           "max_pole_magnitude", "estimator"},
//   "refinement" (when refined: method, status, converged, applied, reason, iterations,
//   evaluations, samples, initial_cost, final_cost, cost_reduction, jacobian_condition),
//   "uncertainty" (when asked: level, method "delta", bode {f_hz, mag, mag_lo, mag_hi, phase_deg,
//   phase_lo_deg, phase_hi_deg} on 100 log-spaced points 0.1-20 Hz, |G| in deg/V,
//   parameter_names, parameters, parameter_covariance), and, when a mode was removed,
//   "removed_mode_hz" and "open_loop_full" (Model JSON).

#include <nlohmann/json.hpp>

#include "vvt/ident/identify.hpp"

namespace vvt::api {

nlohmann::json identification_to_json(const ident::IdentificationResult& result);

}  // namespace vvt::api
