#pragma once
// Residual tests of an identified model, as a system-identification user expects them
// (MATLAB/Octave `resid`): the residual's whiteness and its cross-correlation with the input that
// drove the experiment, each at a confidence level.
//
// Residual eps_j (n samples, the measurement instants after the transient) and excitation x (the
// fast-rate input the model was driven by, tick k_j at instant j).
//  - Whiteness: normalised autocorrelation rho(k) = sum_j eps_j eps_{j+k} / sum_j eps_j^2 at
//    sample lags k = 1 .. M; Ljung-Box Q = n (n + 2) sum_k rho(k)^2 / (n - k), against the
//    chi-square quantile with M degrees of freedom.
//  - Cross-correlation: rho(tau) = sum_j eps_j x(k_j - tau) / sqrt(sum eps^2 sum x(k_j - tau)^2)
//    at fast lags tau = 0 .. M - 1; Box-Pierce Q = n sum_tau rho(tau)^2 against the same quantile.
//    A model that explains the input's effect leaves no correlation (the excitation is
//    independent of the noise in closed loop too, so this holds for the true model).
// Both also report the largest |rho| and the per-lag band z_(1+c)/2 / sqrt(n) of `resid`'s plot.
// In closed loop the output-error residual of even the true model is the measurement noise
// filtered by the loop's sensitivity, so whiteness is informative (how coloured), not a pass/fail
// of the model; the cross-correlation with the external excitation is the model test.

#include <Eigen/Dense>

namespace vvt::ident {

struct ResidualTest {
  int lags = 0;
  double statistic = 0.0;  // Q
  double threshold = 0.0;  // chi-square quantile at the confidence level, `lags` dof
  bool passed = true;      // statistic <= threshold
  double max_abs_correlation = 0.0;
  double correlation_band = 0.0;  // z_(1+c)/2 / sqrt(n)
};

// Standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9).
// InvalidArgument unless 0 < p < 1.
double normal_quantile(double p);
// Chi-square quantile with `dof` degrees of freedom (Wilson-Hilferty; within 1 % for dof >= 5).
double chi_square_quantile(double p, int dof);

// InvalidArgument if confidence is not in (0, 1), lags < 1, or fewer than 2 lags + 2 samples.
ResidualTest residual_whiteness_test(const Eigen::VectorXd& residual, int lags, double confidence);
// ticks: the fast tick of each residual sample; lags whose x index would be negative are skipped.
ResidualTest residual_cross_correlation_test(const Eigen::VectorXd& residual,
                                             const Eigen::VectorXi& ticks, const Eigen::VectorXd& x,
                                             int lags, double confidence);

}  // namespace vvt::ident
