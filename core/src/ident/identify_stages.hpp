#pragma once
// The stages of identify(), which runs them in this order: each reads what the earlier ones fixed
// and fills its part of the result. Internal to vvt_ident.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "vvt/ident/identify.hpp"
#include "vvt/ident/markov_estimation.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::ident::identify_stages {

// What the record and the options fix before any estimation.
struct Plan {
  double period_s = 0.0;    // T, the control (input) period
  double nominal = 0.0;     // of r; e = r - nominal is the PRBS excitation
  Eigen::VectorXd e;        // per tick
  OutputInstants instants;  // the measurements of y on the tick grid
  double ratio = 0.0;       // input periods per measurement (mean)
  int settle = 0;           // ticks discarded at the start
  int lags = 0;             // fast lags of the impulse response estimated
  int q = 0;                // Markov parameters the cover matches
  // Covariance data without remove_mode_hz: the model keeps the residual's disturbance mode.
  bool disturbance_mode_kept = false;
};

// Checks the record and the options (DataError / InvalidArgument, saying which) and sizes the
// problem.
Plan make_plan(const MultirateRecord& record, const IdentifyOptions& options);

// Output instants after the transient and one impulse length (the FIR prediction is complete).
std::vector<Eigen::Index> steady_rows(const Plan& plan);

// The fast-rate Markov parameters of the map to realize (indirect: r -> y, direct: u -> y) and the
// operating point: result.markov, output_offset, the estimator's fit figures and warnings.
void estimate_markov(const MultirateRecord& record, const IdentifyOptions& options,
                     const Plan& plan, IdentificationResult& result);

// The q-Markov Cover realization of result.markov and the open-loop plant it gives (discrete,
// after any resonance removal, and continuous), model_markov and their warnings. A plant with no
// ZOH equivalent is kept as its Tustin equivalent for the refinement to start from, and the
// reason returned; without a refinement to follow that is a NumericalError.
std::optional<std::string> realize(const MultirateRecord& record, const IdentifyOptions& options,
                                   const Plan& plan, IdentificationResult& result);

// result.model_markov and fit.markov_nrmse from `map`, the model of the estimated map (indirect:
// the closed loop r -> y, direct: the plant u -> y).
void set_model_markov(const lti::StateSpace& map, IdentificationResult& result);

// The closed-loop output-error refinement (options.refine == oe) of the realized continuous
// plant, and its uncertainty if asked: on convergence the plant in result is replaced and its
// continuous realization returned; otherwise a warning (or, if the plant had no ZOH equivalent,
// the NumericalError).
std::optional<lti::StateSpace> refine(const MultirateRecord& record, const IdentifyOptions& options,
                                      const Plan& plan,
                                      const std::optional<std::string>& no_zoh_equivalent,
                                      IdentificationResult& result);

// The closed-loop output fit of the final model and the residual tests: result.diagnostics,
// fit.closed_loop_output_nrmse and the residual warning. `refined` is simulated in the exact
// multirate loop; the cover's model by its closed loop.
void diagnose(const MultirateRecord& record, const IdentifyOptions& options, const Plan& plan,
              const std::optional<lti::StateSpace>& refined, IdentificationResult& result);

}  // namespace vvt::ident::identify_stages
