#pragma once
// A simulated closed-loop PRBS experiment on the paper's bench loop (Ren & Zhu 2011, Table 2):
// P controller u(k) = u_ff + kp (r(k) - y_held(k)) every input tick, acting on the last cam-phase
// measurement held; reference = nominal + inverse PRBS; measurements every N ticks or at an
// arbitrary period, quantised and noisy. The continuous plant is propagated exactly (ZOH-exact
// matrix exponential) from event to event (ticks and measurement instants).

#include <cstdint>

#include <Eigen/Dense>

#include "vvt/ident/multirate_record.hpp"
#include "vvt/ident/prbs.hpp"
#include "vvt/lti/state_space.hpp"
#include "vvt/lti/transfer_function.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::ident {

struct SyntheticExperimentOptions {
  double input_period_s = 0.005;
  int output_every_ticks = 4;    // N (20 ms at 1500 rpm, 6 = 30 ms at 1000 rpm)
  double output_period_s = 0.0;  // > 0: arbitrary measurement period (e.g. 1/30 s), overrides N
  double output_phase_s = 0.0;   // time of the first measurement
  double kp = 0.1;               // V/deg
  double reference_nominal_deg = 14.0;
  PrbsSpec prbs{13, 12.0, 1, 1};  // inverse PRBS order 13, +-12 deg, one period
  double lead_in_s = 0.0;         // constant reference (nominal) recorded before the PRBS
  double quantization_deg = 1.0;  // sensor resolution; 0 = none
  double noise_std_deg = 0.0;     // white Gaussian measurement noise before quantisation
  std::uint64_t seed = 1;
  // u_ff = r_nominal / G(0), so that the loop settles at the nominal phase (the bench's operating
  // point); the loop starts in that steady state.
  bool feedforward = true;
  // Actuator offset u0 (V): the plant sees u - u0, so holding any phase takes u0 more command
  // (e.g. a spring preload); u_ff includes it. Gives a nonzero u operating point at 0 deg.
  double input_offset_v = 0.0;
};

struct SyntheticExperiment {
  MultirateRecord record;
  Eigen::VectorXd y_true;  // noise-free plant output at the measurement instants
};

// Throws InvalidArgument for a non-SISO or discrete plant or inconsistent options.
SyntheticExperiment simulate_prbs_experiment(const lti::StateSpace& continuous_plant,
                                             const SyntheticExperimentOptions& options);
SyntheticExperiment simulate_prbs_experiment(const lti::TransferFunction& continuous_plant,
                                             const SyntheticExperimentOptions& options);

}  // namespace vvt::ident
