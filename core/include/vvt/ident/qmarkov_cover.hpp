#pragma once
// q-Markov Cover realization (algorithms.md §2.3, §3), SISO: a model of order n that matches the
// first q Markov parameters h_0 .. h_{q-1} and output covariance parameters R_0 .. R_{q-1}.

#include <Eigen/Dense>

#include "vvt/lti/state_space.hpp"

namespace vvt::ident {

// §2.3: R_i = sum_{j=0}^{L-1-i} h_{i+j} w h_j, i = 0 .. q-1 (L = h.size(), w = input intensity).
// InvalidArgument if q > L.
Eigen::VectorXd covariance_parameters(const Eigen::VectorXd& h, int q, double w = 1.0);

// §3.1: D_q = R_q - H_q W_q H_q', symmetrised; R_q symmetric Toeplitz of R, H_q lower-triangular
// Toeplitz of h. q x q.
Eigen::MatrixXd cover_data_matrix(const Eigen::VectorXd& h, const Eigen::VectorXd& r, int q,
                                  double w = 1.0);

// §3.1 with the Hankel form D_q = Hk Hk' (W = w), Hk(i, s) = h_{i+s+1}, s = 0 .. J-1 with
// J = L - q: only Markov parameters that were estimated enter, so a truncated impulse response of
// an order-n system still gives rank n exactly (the Toeplitz form loses that at the truncation).
Eigen::MatrixXd hankel_data_matrix(const Eigen::VectorXd& h, int q, double w = 1.0);

// A data-matrix eigenvalue gap lambda_n / lambda_{n+1} at least this large marks a clear order.
inline constexpr double kOrderGapRatio = 10.0;

// §3.2: among the positive eigenvalues (sorted descending), the largest n <= max_order whose gap
// lambda_n / lambda_{n+1} is at least kOrderGapRatio; if there is none, the n of the largest gap.
// (The largest gap alone picks 1 on the simulated phaser at 1500 rpm, lambda = 420.7, 6.71, 0.51,
// ...: the fast pole's 13x gap is smaller than the slow one's 63x, yet both are modes.) The gap
// ratio at n is reported (infinity if lambda_{n+1} <= 0).
struct OrderSuggestion {
  int order = 0;
  double gap_ratio = 0.0;
};
OrderSuggestion suggest_order(const Eigen::VectorXd& eigenvalues_descending, int max_order);

struct CoverOptions {
  int q = 0;      // Markov / covariance parameters matched (q >= order + 1)
  int order = 0;  // 0 = suggest_order
  int max_auto_order = 8;
  double w = 1.0;                // input intensity W used in the covariances
  bool strictly_proper = false;  // force D = 0 (h_0 is noise)
  // Least-squares refinement of B (and D unless strictly proper) on all given Markov parameters,
  // keeping (A, C) (§3.3): min sum_i |h_i - C A^{i-1} B|^2.
  bool refine = true;
  double ts = 0.005;  // sample period of the model
};

struct CoverResult {
  lti::StateSpace model;        // discrete, period options.ts
  Eigen::VectorXd eigenvalues;  // of the data matrix, descending (the order-selection values)
  int order = 0;
  OrderSuggestion suggestion;
};

// Realization from a given q x q data matrix dq (symmetric, positive semidefinite up to noise).
// h: Markov parameters h_0 .. h_{L-1} (L >= q). DataError / NumericalError as below.
CoverResult q_markov_cover_from_data_matrix(const Eigen::VectorXd& h, const Eigen::MatrixXd& dq,
                                            const CoverOptions& options);

// h: Markov parameters h_0 .. h_{L-1} (L >= q); r: covariances R_0 .. R_{q-1} (W-weighted as in
// covariance_parameters). DataError if the data are not identifiable at the requested order
// (non-positive eigenvalue, q too small); NumericalError if the realization is ill-conditioned or
// the model is unstable (change q or the order).
CoverResult q_markov_cover(const Eigen::VectorXd& h, const Eigen::VectorXd& r,
                           const CoverOptions& options);

}  // namespace vvt::ident
