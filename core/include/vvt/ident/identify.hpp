#pragma once
// Closed-loop multirate identification of the cam-phaser plant (algorithms.md §2–4):
// fast-rate Markov parameters from a PRBS closed-loop experiment, q-Markov Cover realization with
// order selection, conversion to the open-loop plant, ZOH d2c, optional resonance removal.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "vvt/ident/multirate_record.hpp"
#include "vvt/ident/output_error_refinement.hpp"
#include "vvt/ident/residual_resonance.hpp"
#include "vvt/ident/residual_tests.hpp"
#include "vvt/lti/state_space.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::ident {

enum class IdentifyMethod {
  // r -> y closed loop by q-Markov Cover, then G = H (I - H)^-1 / kp (§4.1). Biased when the bench
  // controller acts on the held slow measurement (the loop is then N-periodic).
  indirect,
  // Plant impulse response u -> y directly, PRBS reference as instrument (IV least squares over the
  // actual output instants), then the same realization. Unbiased by the periodic loop.
  direct,
};

// Output covariances R_i in the q-Markov data matrix (algorithms.md §2.3).
enum class IdentifyCovariance {
  // From the Markov parameters only (R_i = sum h W h): the PRBS response, noise-free.
  markov,
  // Markov part (W = the input variance) plus the resonance of the residual the PRBS does not
  // explain (residual_resonance.hpp): models then carry the engine-cycle mode as in the paper.
  data,
};

// What follows the q-Markov Cover model (output_error_refinement.hpp).
enum class IdentifyRefinement {
  none,  // the cover's model as it is
  // Closed-loop output error: the plant's continuous coefficients and y_op fitted by
  // Levenberg-Marquardt to the measured phase of the loop simulated from r.
  oe,
};

const char* to_string(IdentifyMethod method);
const char* to_string(IdentifyCovariance covariance);
const char* to_string(IdentifyRefinement refinement);
// "none" | "oe"; InvalidArgument otherwise.
IdentifyRefinement identify_refinement_from_string(const std::string& text);
// "markov" | "data"; InvalidArgument otherwise.
IdentifyCovariance identify_covariance_from_string(const std::string& text);
// "indirect" | "direct"; InvalidArgument otherwise.
IdentifyMethod identify_method_from_string(const std::string& text);

struct IdentifyOptions {
  IdentifyMethod method = IdentifyMethod::direct;
  // q, number of Markov parameters matched by the cover; 0 = markov_per_rate x the rate ratio N
  // (Table 2: q = 60 at N = 4, 90 at N = 6), at most a third of the impulse length.
  int markov_count = 0;
  int markov_per_rate = 15;
  int order = 0;           // model order n (closed loop = open loop); 0 = suggest_order
  int max_auto_order = 8;  // upper bound for the automatic order choice
  double kp = 0.1;         // bench P gain (V/deg), u = kp (r - y_held) + u_op
  std::optional<double> remove_mode_hz;  // remove the resonant pair nearest this frequency (Hz)
  // Nominal reference (deg) subtracted from r to get the PRBS excitation; unset = mean of r.
  std::optional<double> reference_nominal;
  double settle_s = 0.0;  // discard this much data at the start (transient)
  // Fast lags of the impulse response estimated; 0 = impulse_length_s, at most what the record
  // supports (3 usable output samples per lag).
  int impulse_length = 0;
  double impulse_length_s = 1.5;  // the closed loop has settled within it on the paper's plants
  bool drift = false;             // add a linear drift term to the least-squares estimators
  IdentifyCovariance covariance = IdentifyCovariance::markov;
  ResidualResonanceOptions resonance;  // covariance == data: when a residual line is a mode
  // Residual tests (IdentificationResult::diagnostics): confidence level and number of lags.
  double test_confidence = 0.99;
  int test_lags = 20;
  // The cover's plant after any resonance removal. Not attempted (status skipped) for a
  // data-covariance model that keeps its resonance: that mode is a disturbance's.
  IdentifyRefinement refine = IdentifyRefinement::oe;
  OutputErrorOptions refinement;  // reference_nominal and first_tick are set by identify()
  // Frequency-response and parameter uncertainty of the refined model (IdentificationResult::
  // uncertainty); needs refine = oe.
  bool uncertainty = false;
  double uncertainty_level = 0.95;  // also diagnostics.accuracy's
};

// Something the caller should know about a result that was returned: a code a program can act on
// and a message for a person. Errors (no result) stay exceptions.
enum class IdentifyWarningCode {
  // Indirect method at a rate ratio above 1: the bench controller acts on the held slow
  // measurement, so the loop is N-periodic and G = H (1 - H)^-1 / kp is biased (on the paper's
  // plant, noise-free: 4 % at N = 3, 7 % at N = 4; with noise 10-16 % at N = 6-8). The direct
  // method is not.
  indirect_periodic_loop,
  // The data matrix eigenvalue gap at the chosen order is small (lambda_n / lambda_n+1 < 10):
  // the order is poorly determined by the data.
  weak_order_gap,
  // The Markov estimator's condition estimate exceeds 1e4: the estimates lose that many digits
  // to the data's noise.
  ill_conditioned_estimator,
  // The closed-loop residual is correlated with the excitation beyond the confidence level
  // (diagnostics.cross_correlation): part of the excitation's effect on y is not in the model
  // (bias: e.g. the periodic loop of the indirect method, or a too low order).
  residual_correlated_with_excitation,
  // The output-error refinement did not converge or was refused (refinement.reason): the model
  // returned is the q-Markov Cover's, unrefined.
  refinement_failed,
  // The plant has a mode the data cannot determine (IdentifyDiagnostics::unresolved_modes): a
  // lightly damped pair above the measurement Nyquist frequency, which the cam-phase samples see
  // only as its alias, where a periodic disturbance (the engine cycle) looks the same; or a pole
  // that decays within a fraction of the control period. Typically the order is too high.
  unresolved_mode,
};
const char* to_string(IdentifyWarningCode code);

struct IdentifyWarning {
  IdentifyWarningCode code;
  std::string message;
};

struct FitMetrics {
  double closed_loop_output_nrmse = 0.0;  // simulated vs measured y at the output instants
  double markov_nrmse = 0.0;              // model Markov parameters vs estimated ones (first q)
  double eigenvalue_gap_ratio = 0.0;      // lambda_n / lambda_{n+1} (inf printed as 0 if n = all)
  double max_pole_magnitude = 0.0;        // of the discrete open-loop model
  std::string estimator;  // "least-squares" (indirect) | "iv-least-squares" (direct)
  // Estimated condition number of the Markov estimator's equations (always set): the scaled
  // regressor's for least squares, the scaled IV correlation matrix's (1 / rcond) for IV.
  double estimator_condition = 0.0;
  std::string estimator_solver;  // "normal-equations" | "qr" | "lu"
};

// A pole (or pole pair) of the final continuous plant that the data cannot determine.
struct UnresolvedMode {
  enum class Kind {
    // A pair with damping below kAliasedModeDamping whose frequency is above the measurement
    // Nyquist frequency.
    aliased,
    // A pole with |p| T > kSubTickPoleDecay: it decays within a fraction of the control period.
    sub_tick,
  };
  Kind kind = Kind::aliased;
  double real_rad_s = 0.0;  // the pole p (the upper one of a pair)
  double imag_rad_s = 0.0;
  double frequency_hz = 0.0;  // |Im p| / 2 pi
  double damping = 1.0;       // -Re p / |p|
  double alias_hz = 0.0;      // aliased: where the measurements see it (0 .. Nyquist)
};
const char* to_string(UnresolvedMode::Kind kind);

// A pair damped less than this above the measurement Nyquist frequency is an alias (the paper's
// plants are damped well above it; an order too high puts an almost undamped pair there).
inline constexpr double kAliasedModeDamping = 0.1;
// A pole p with |p| T above this decays by e^-10 within one control period.
inline constexpr double kSubTickPoleDecay = 10.0;

// The poles of a continuous plant that neither the control period T nor the measurement period
// resolves, one entry per pair (the upper pole). InvalidArgument for non-positive periods.
std::vector<UnresolvedMode> unresolved_modes(const lti::StateSpace& continuous_plant,
                                             double control_period_s, double measurement_period_s);

// How accurate the refined model is predicted to be, from the fit's parameter covariance: the
// band's relative half-width sqrt((d|G| / |G|)^2 + dphase^2) at `level`, the largest over 40
// log-spaced frequencies in f_lo_hz .. f_hi_hz (the band the accuracy target is stated on). The
// variance falls as 1 / record length: a record (this / target)^2 times as long is predicted to
// reach a target. On the seeded plant set every cell over 3 % had this above 3 %, and every cell
// with it within 3 % met 3 % (tests/bench/RESULTS.md).
struct PredictedAccuracy {
  double level = 0.95;
  double f_lo_hz = 0.1;
  double f_hi_hz = 5.0;
  double max_relative_half_width = 0.0;
  double at_hz = 0.0;  // where the largest is
};

// Typed diagnostics of a result (the validation a system-identification user expects).
struct IdentifyDiagnostics {
  double confidence = 0.99;           // of the residual tests
  double estimator_condition = 0.0;   // = fit.estimator_condition
  std::string estimator_solver;       // = fit.estimator_solver
  double eigenvalue_gap_ratio = 0.0;  // lambda_n / lambda_n+1 of the data matrix (0: n = all)
  double pole_radius = 0.0;           // max |pole| of the realized discrete model (before removal)
  double closed_loop_pole_radius = 0.0;          // max |pole| of the discrete closed loop r -> y
  double measurement_nyquist_hz = 0.0;           // half the mean rate of the measurements of y
  std::vector<UnresolvedMode> unresolved_modes;  // of the final continuous plant
  std::optional<PredictedAccuracy> accuracy;     // set when the refinement was applied
  // Residual: measured y minus the closed-loop model's output driven by the excitation, at the
  // measurement instants after the transient (residual_tests.hpp).
  int residual_samples = 0;
  ResidualTest whiteness;          // residual autocorrelation, measurement lags 1 .. test_lags
  ResidualTest cross_correlation;  // residual vs the excitation, tick lags 0 .. test_lags - 1
};

// How the output-error refinement went (set when IdentifyOptions::refine != none).
struct RefinementReport {
  IdentifyRefinement method = IdentifyRefinement::oe;
  OutputErrorStatus status = OutputErrorStatus::no_descent;
  bool applied = false;  // the model returned is the refined one (status == converged)
  std::string reason;    // why not, when not applied
  int iterations = 0;
  int evaluations = 0;        // loop simulations
  int samples = 0;            // measurements in the cost
  double initial_cost = 0.0;  // mean squared residual (deg^2), cover model with y_op fitted
  double final_cost = 0.0;
  double cost_reduction = 0.0;      // 1 - final / initial
  double jacobian_condition = 0.0;  // column-scaled Jacobian (SVD)
};

// Delta-method uncertainty of the refined model (from its Jacobian and the residual's
// autocovariance): the pointwise band of the frequency response and the parameter covariance.
struct IdentifyUncertainty {
  double level = 0.95;
  std::string method = "delta";
  FrequencyBand bode;                        // 100 log-spaced points 0.1-20 Hz, |G| in deg/V
  std::vector<std::string> parameter_names;  // a_{n-1} .. a_0, b_{n-1} .. b_0, y_op
  Eigen::VectorXd parameters;
  Eigen::MatrixXd parameter_covariance;
};

struct IdentificationResult {
  IdentifyMethod method = IdentifyMethod::direct;
  lti::StateSpace open_loop;             // discrete, ts = input period (after resonance removal)
  lti::StateSpace open_loop_continuous;  // ZOH d2c of open_loop
  lti::TransferFunction open_loop_tf;    // continuous transfer function
  lti::StateSpace open_loop_full;  // discrete, before resonance removal (== open_loop if none)
  // Discrete r -> y, time-invariant: the loop measured every tick (the bench's multirate loop is
  // periodic; the residual diagnostics simulate that exactly). Indirect: realized, direct or
  // refined: formed from open_loop and kp.
  lti::StateSpace closed_loop;
  Eigen::VectorXd markov;        // estimated fast-rate Markov parameters h_0 ... h_{L-1}
  Eigen::VectorXd model_markov;  // the returned model's h_0 ... h_{L-1} (same map as markov)
  Eigen::VectorXd eigenvalues;   // of the data matrix D_q, descending (order selection)
  int order = 0;                 // realized order (before resonance removal)
  int q = 0;
  double output_offset = 0.0;  // estimated y operating point (deg)
  std::optional<double> removed_mode_hz;
  IdentifyCovariance covariance = IdentifyCovariance::markov;
  ResidualResonance residual_resonance;  // covariance == data only
  FitMetrics fit;
  IdentifyDiagnostics diagnostics;
  std::optional<RefinementReport> refinement;
  std::optional<IdentifyUncertainty> uncertainty;
  std::vector<IdentifyWarning> warnings;
};

// Throws DataError (too few samples, no excitation, unusable rate ratio, non-identifiable data) or
// NumericalError (ill-conditioned realization, no real ZOH logarithm), each saying what is wrong.
IdentificationResult identify(const MultirateRecord& record, const IdentifyOptions& options = {});

}  // namespace vvt::ident
