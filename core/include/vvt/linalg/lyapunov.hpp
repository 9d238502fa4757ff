#pragma once
// Lyapunov, Stein and Sylvester equations (Bartels-Stewart on the real Schur form).

#include <Eigen/Dense>

namespace vvt::linalg {

struct LyapunovSolution {
  Eigen::MatrixXd x;
  // ||equation(X)||_F / (sum of the norms of its terms, e.g. 2 ||A X|| + ||Q||): a relative
  // backward error, ~1e-16 for a good solve whatever the data's scale.
  double residual = 0.0;
  double condition_estimate = 0.0;  // 1 / sep estimate; large means ill-conditioned
};

// The acceptance threshold drivers apply to `residual` (half the digits of a double).
inline constexpr double kLyapunovResidualLimit = 1e-8;

// A X + X A' + Q = 0. Throws NumericalError if A has eigenvalues with lambda_i + lambda_j ~ 0.
LyapunovSolution solve_continuous_lyapunov(const Eigen::MatrixXd& a, const Eigen::MatrixXd& q);

// A X A' - X + Q = 0 (Stein). Throws NumericalError if lambda_i * lambda_j ~ 1.
LyapunovSolution solve_discrete_lyapunov(const Eigen::MatrixXd& a, const Eigen::MatrixXd& q);

// A X + X B + C = 0. Throws NumericalError if A and -B share an eigenvalue.
Eigen::MatrixXd solve_sylvester(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                const Eigen::MatrixXd& c);

}  // namespace vvt::linalg
