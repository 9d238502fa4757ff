#pragma once
// The paper's three OCC controller structures on any SISO plant, and the PI baseline, all returned
// as a Controller in error form (e = r - y in deg -> command in V relative to u0), continuous (if
// the design is continuous) plus Tustin at the bench period (algorithms.md §10):
//   single      (Eq. 29): design plant = the plant; Dp = B; controller K(s).
//   integrator  (Eq. 30): controller -> 1/s -> plant. A = [[Ap, Bp], [0, 0]], B = Dp = [0; 1],
//                         Cy = M = [Cp, Dp_ff]; implemented as K3(s)/s.
//   dual_input  (Eq. 31): u = u1 + integral(u2). A = [[Ap, Bp], [0, 0]],
//                         B = Dp = [[Bp, 0], [0, 1]], Cy = M = [Cp, Dp_ff], Du = [Dp_ff, 0],
//                         Wp = I2 * wp, R = diag(r1, r2); implemented as K1(s) + K2(s)/s.
// The PI baseline is in pi_controller.hpp.
// A continuous plant gets a continuous design (then Tustin); a discrete plant gets the direct
// discrete (one-step predictor) design at its own period, with Wp, V taken as discrete covariances.

#include <optional>
#include <string_view>

#include <Eigen/Dense>

#include "vvt/control/controller.hpp"
#include "vvt/control/lqg.hpp"
#include "vvt/control/occ.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::control {

enum class OccVariant { single, integrator, dual_input };
std::string_view to_string(OccVariant variant);
OccVariant occ_variant_from_string(std::string_view name);  // InvalidArgument listing the names

struct OccDesignSpec {
  OccVariant variant = OccVariant::single;
  double wp = 1.0;             // process-noise intensity per noise channel
  double v = 0.01;             // measurement-noise intensity
  Eigen::VectorXd r;           // 1 entry (single, integrator) or 2 (dual_input); empty: 1 (and 20)
  std::optional<double> ybar;  // output variance bound (deg^2) ...
  std::optional<double> q;     // ... or a fixed output weight (exactly one of the two)
  double bench_ts = 0.005;     // period of the discrete controller (s)
  OccOptions options;
  Limits limits;
};

// The augmented design plant of a variant (exposed for tests and analysis).
LqgPlant occ_design_plant(const lti::StateSpace& plant, OccVariant variant);

// Throws InvalidArgument (bad plant/spec), OccInfeasible, NumericalError (design impossible).
Controller design_occ_controller(const lti::StateSpace& plant, const OccDesignSpec& spec);

}  // namespace vvt::control
