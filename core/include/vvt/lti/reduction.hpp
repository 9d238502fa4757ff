#pragma once
// Model reduction.

#include <Eigen/Dense>

#include "vvt/lti/state_space.hpp"

namespace vvt::lti {

// Removes the oscillatory pole pair whose natural frequency (Hz) is closest to target_hz, by modal
// decomposition (real Schur form + Sylvester decoupling) and truncation. keep_dc_gain residualises
// the removed mode so the DC gain is unchanged. Throws InvalidArgument if no complex pair lies
// within `tolerance_rel` (relative) of the target.
struct ResonanceRemoval {
  StateSpace reduced;
  double removed_frequency_hz = 0.0;
  double removed_damping = 0.0;
};
ResonanceRemoval remove_resonance(const StateSpace& sys, double target_hz, bool keep_dc_gain = true,
                                  double tolerance_rel = 0.5);

// Balanced truncation of a stable system to `order` states (square-root method). match_dc uses
// singular perturbation instead of truncation so the DC gain is kept.
struct BalancedReduction {
  StateSpace reduced;
  Eigen::VectorXd hankel_singular_values;
  double error_bound = 0.0;  // 2 * sum of discarded HSVs (H-infinity norm bound)
};
BalancedReduction balanced_truncation(const StateSpace& stable_sys, int order,
                                      bool match_dc = false);

}  // namespace vvt::lti
