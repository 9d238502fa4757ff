#pragma once
// Fast-rate Markov parameters from multirate PRBS data (algorithms.md §2).
//
// Output instants off the tick grid. The input is zero-order held, so a measurement at
// t = kT + alpha T (0 < alpha < 1) depends on exactly the same inputs u(..k) as the grid sample
// y(k+1); it lies between the fast-rate samples y(k) and y(k+1) of the same continuous output.
// Every estimator below models it as (1 - alpha) y(k) + alpha y(k+1), i.e. each regressor at lag l
// is (1 - alpha) x(k - l) + alpha x(k + 1 - l). Causality stays exact (lag 0 is never used for
// strictly proper maps, so x(k+1) never enters), the estimated h_l are still the tick-grid Markov
// parameters, and the interpolation error is at most T^2/8 max|y''| (the response of a 5 ms ZOH
// plant is smooth on that scale). Rounding the instant to a tick instead would add a delay of up
// to one tick. On-grid instants (alpha = 0) are the exact single-rate model.

#include <optional>
#include <vector>

#include <Eigen/Dense>

namespace vvt::ident {

// Measurement instants on the tick grid: t_j = (tick_j + frac_j) T with 0 <= frac_j < 1.
struct OutputInstants {
  Eigen::VectorXi tick;
  Eigen::VectorXd frac;
  Eigen::VectorXd y;
};

// Places measurement times (s) on the grid of period T (times within 1e-9 T of a tick are on it).
OutputInstants place_on_grid(const Eigen::VectorXd& y_time, const Eigen::VectorXd& y, double T);

// True if every frac is zero and the ticks have one constant stride N; then *stride = N.
bool uniform_on_grid(const OutputInstants& instants, int* stride);

// True if the operating point cancels by itself from the correlations over `count` consecutive
// output instants of tick stride N: N odd (with gcd(N, m) = 1) and count a multiple of 2m, so
// that the instants visit every residue mod 2m once and both sum_j u(k_j - tau) and
// sum_j (-1)^k_j vanish. Over an odd number of m-sample blocks, or for even N, they do not; there
// the operating point must be estimated with the response (exact_correlation_fit does).
bool operating_point_cancels(int stride, long count, int m);

// §2.2 exact multirate correlation and deconvolution of the inverse PRBS (hold 1), with the
// operating point y_op either given or estimated jointly with the response.
// excitation: the anti-periodic inverse PRBS e(k), k = 0.., with e(k + m) = -e(k) (values before
// index 0 are its anti-periodic extension). ticks: m p consecutive output instants N j + phi
// (steady state, p >= 1 whole m-blocks, any parity) with gcd(N, m) = 1; y: the outputs there.
// Over such instants the lagged products e(k - tau) e(k - l) are m-periodic and every residue
// mod m is visited p times, so the correlation (Gram) matrix of the lag regressors is exactly
// the inverse PRBS autocorrelation C(tau, l) = a^2 [(1 + 1/m) delta - (1/m) (-1)^(tau + l)],
// known in closed form; the normal equations are then exactly those of least squares over these
// instants (the Gram path is proven equivalent here, not estimated), and are solved in closed form:
//  - y_op given: the full m-lag folded response f = C^-1 R(y - y_op) (no truncation assumed); the
//    first `lags` are returned. Condition m + 1.
//  - y_op unset: the regression y(k) = c + sum_{l < lags} f_l e(k - l) with the constant column
//    (the bordered system [C_L u; u' 1] [f; c] = [R; mean y], u(tau) = the mean of e(k_j - tau)),
//    by the Schur complement s = 1 - u' C_L^-1 u. It holds for any N and any number of blocks; for
//    lags < m it assumes the response has decayed within `lags` (as least squares does). With
//    lags = m the constant is not identifiable from one block (m equations, m + 1 unknowns) nor
//    at even N (it equals the alternating sum of the lag regressors; s = 0): refused (DataError).
// DataError if the conditions (whole m-blocks, constant stride, gcd) do not hold.
struct ExactCorrelationFit {
  Eigen::VectorXd f;    // f_0 .. f_{lags-1}
  double offset = 0.0;  // the y_op used: given, or estimated
  bool offset_estimated = false;
  // 1-norm condition number of the (diagonally scaled) equations solved, computed exactly from
  // their closed-form inverse (m + 1, the 2-norm one, when y_op is given).
  double condition = 0.0;
  // Schur complement s in (0, 1] of the constant (1 when y_op cancels; 0 = not identifiable).
  double offset_schur = 1.0;
};
ExactCorrelationFit exact_correlation_fit(const Eigen::VectorXd& excitation, int m,
                                          double amplitude, const Eigen::VectorXi& ticks,
                                          const Eigen::VectorXd& y, std::optional<double> y_op,
                                          int lags);
// The response f of exact_correlation_fit.
Eigen::VectorXd exact_correlation_markov(const Eigen::VectorXd& excitation, int m, double amplitude,
                                         const Eigen::VectorXi& ticks, const Eigen::VectorXd& y,
                                         std::optional<double> y_op, int lags);

// Result of the least-squares estimators: h_l for l = 0 .. size-1 (lags below first_lag are 0),
// the constant c_0 (operating point) and drift c_1 per output sample.
struct MarkovFit {
  Eigen::VectorXd h;
  double offset = 0.0;
  double drift = 0.0;
  double residual_rms = 0.0;
  int samples_used = 0;
  // Estimated 2-norm condition number of the (column-scaled) regressor / correlation matrix the
  // parameters were solved from, and how: "normal-equations" (least squares, only where the
  // condition makes it as accurate as QR), "qr" (least squares otherwise), "lu" (IV equations).
  double condition = 0.0;
  const char* solver = "";
};

struct LeastSquaresOptions {
  int first_lag = 1;     // 1 for strictly proper maps (h_0 = 0); 0 estimates h_0 too
  int lags = 300;        // highest lag estimated is first_lag + lags - 1
  bool drift = false;    // add c_1 j
  int first_sample = 0;  // ignore output instants before this tick (transient)
};

// The FIR prediction sum_l h_l x~_j(l) at the instants j (h_0 .. h_{L-1}; x~ interpolated as
// above; inputs before tick 0 count as 0). InvalidArgument if an instant lies beyond the record.
Eigen::VectorXd predict_from_markov(const Eigen::VectorXd& x, const Eigen::VectorXd& h,
                                    const OutputInstants& instants);

// §2.4: y(j) = sum_l h_l x~_j(l) + c_0 [+ c_1 j] + e(j) over every output instant whose lags lie
// inside the record. x~ is the (interpolated, see above) regressor. Solved through the Gram
// matrix (fast polyphase products) only when its condition estimate kappa_G = kappa^2 is below
// kNormalEquationsMaxCondition, where the normal equations lose at most kappa^2 eps <= 1e-8
// relative, no more than QR's kappa^2 eps ||r|| term for noisy data; otherwise by column-pivoted
// Householder QR of the regressor matrix (algorithms.md §2.4). DataError if there are too few
// usable samples or the regressors are not excited (numerical rank below the column count).
constexpr double kNormalEquationsMaxCondition = 1e8;  // of the scaled Gram matrix
// Estimated condition above which the estimates carry no digits worth having: refused.
constexpr double kMarkovMaxCondition = 1e10;
MarkovFit least_squares_markov(const Eigen::VectorXd& x, const OutputInstants& instants,
                               const LeastSquaresOptions& options);

// Instrumental-variable form for closed-loop data: regressor x (measured fast input u), instrument
// z (the external PRBS excitation, uncorrelated with the noise). The cross-correlation equations
// sum_j z~_j(tau) [y_j - sum_l h_l x~_j(l) - c] = 0, tau over the same lags (and the constant),
// averaged over the actual output instants, solved by LU in double precision; its condition
// estimate is always reported, and equations above kMarkovMaxCondition are refused (DataError).
MarkovFit instrumental_variable_markov(const Eigen::VectorXd& x, const Eigen::VectorXd& z,
                                       const OutputInstants& instants,
                                       const LeastSquaresOptions& options);

}  // namespace vvt::ident
