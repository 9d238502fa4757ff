#pragma once
// Closed-loop output-error refinement of an identified plant (issue 14): the continuous plant's
// transfer-function coefficients and the output operating point are fitted by Levenberg-Marquardt
// so that the simulated bench loop, driven by the recorded reference r alone, reproduces the
// measured phase at the measurement instants. The loop is the experiment's (the P controller on
// the held measurement, the exact multirate hold: loop::ProportionalLoop). r is independent of the
// measurement noise, so the fit is unbiased in closed loop; the noise the loop feeds back only
// colours the residual, which the covariance accounts for.
//
// Parametrisation: G(s) = B(s) / A(s), A monic of degree n, B of degree n - 1, in the frequency
// normalised by w_s = |a_0|^(1/n) of the start (s = w_s s~): theta = (a~_{n-1} .. a~_0,
// b~_{n-1} .. b~_0, y_op), a~_i = a_i / w_s^(n-i), b~_i likewise. Why: (1) the coefficients of the
// normalised polynomials are O(1) for any pole spread in the paper's range (a raw a_0 spans 1-400
// rad^2/s^2), so the Jacobian's columns are comparable before Marquardt's own scaling; (2) unlike
// poles and residues, coefficients are smooth through repeated poles and through the passage from
// a real pair to a complex one, which a fit between the two must be free to cross; (3) the map is
// polynomial, so the finite-difference Jacobian is accurate. n is the start model's order.

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "vvt/ident/multirate_record.hpp"
#include "vvt/lti/state_space.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::ident {

struct OutputErrorOptions {
  int max_iterations = 40;
  // Converged when an accepted step lowers the cost by less than this fraction, or when the
  // scaled step is below step_tolerance (relative to the scaled parameters).
  double cost_tolerance = 1e-9;
  double step_tolerance = 1e-7;
  // The column-scaled Jacobian's condition number above which the fit is refused (the data do
  // not determine the parameters: e.g. an order above the plant's).
  double max_condition = 1e6;
  double reference_nominal = 0.0;  // r at rest (deg): the loop is driven by r - this
  int first_tick = 0;              // measurements before this tick are not in the cost
  // Noise model: an AR model of this order fitted to the output error, whose inverse whitens the
  // criterion (the loop feeds the measurement noise back, so the output error is coloured; a
  // fixed filter keeps the fit unbiased, the right one makes it efficient). 0 = plain output
  // error. Refitted noise_model_passes times.
  int noise_model_order = 20;
  int noise_model_passes = 1;  // 2 and 3 changed no figure on the plant set, and cost 25 %
  // Residual covariance for the parameter covariance: autocovariance lags in measurement samples
  // (Bartlett taper). 0 = chosen from the record (the 1.5 s impulse length).
  int covariance_lags = 0;
};

enum class OutputErrorStatus {
  converged,
  max_iterations,     // stopped before converging: the fit is not returned as a result
  ill_conditioned,    // the Jacobian's condition exceeds max_condition
  unstable_start,     // the start model is not a stable continuous plant
  no_descent,         // no step lowered the cost (the start is a minimum to the step size)
  insufficient_data,  // fewer than 3 measurements per parameter after first_tick
  // Not attempted by identify(): a data-covariance model with its resonance kept (that mode is the
  // residual's, a disturbance r does not excite; the output error cannot place it).
  skipped,
};
const char* to_string(OutputErrorStatus status);

struct OutputErrorFit {
  OutputErrorStatus status = OutputErrorStatus::no_descent;
  std::string reason;  // for a person, when status != converged
  int order = 0;
  lti::TransferFunction plant;  // continuous; den monic (the start's when not converged)
  double output_offset = 0.0;   // y_op (deg)
  int iterations = 0;           // accepted steps, all passes
  int noise_model_order = 0;    // of the whitening filter in the final criterion
  int evaluations = 0;          // loop simulations (Jacobian columns included)
  int samples = 0;              // measurements in the cost
  // The final criterion (mean squared whitened output error, deg^2) at the start (y_op fitted)
  // and at the end; output_rms is the plain output error's RMS at the end (deg).
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double output_rms = 0.0;
  double jacobian_condition = 0.0;  // column-scaled Jacobian at the end (SVD)
  double frequency_scale = 0.0;     // w_s (rad/s)
  // Physical parameters (a_{n-1} .. a_0, b_{n-1} .. b_0 of the unnormalised G, y_op), their names,
  // and their covariance from the residual's autocovariance (sandwich estimator): set when the fit
  // converged.
  Eigen::VectorXd parameters;
  std::vector<std::string> parameter_names;
  Eigen::MatrixXd covariance;
  bool converged() const { return status == OutputErrorStatus::converged; }
  double cost_reduction() const {
    return initial_cost > 0.0 ? 1.0 - final_cost / initial_cost : 0.0;
  }
};

// `start`: continuous SISO plant (e.g. the q-Markov Cover's open_loop_continuous), stable; its
// direct term is dropped (the fitted plant is strictly proper). kp the bench P gain (V/deg).
// Throws InvalidArgument (plant, kp, options) and DataError (a record that cannot be used); a fit
// that fails is a status with a reason, not an exception, and never NaN.
OutputErrorFit refine_output_error(const lti::StateSpace& start, const MultirateRecord& record,
                                   double kp, const OutputErrorOptions& options = {});

// Delta-method band of a converged fit's frequency response at `f_hz`: |G| in
// exp(+-z sigma_ln|G|) and arg G +- z sigma_arg (z the two-sided normal quantile of `level`).
struct FrequencyBand {
  std::vector<double> f_hz, mag, mag_lo, mag_hi, phase_deg, phase_lo_deg, phase_hi_deg;
};
FrequencyBand frequency_response_band(const OutputErrorFit& fit, const std::vector<double>& f_hz,
                                      double level);

}  // namespace vvt::ident
