#pragma once
// Lyapunov, Stein and Sylvester equations (Bartels-Stewart on the real Schur form).

#include <Eigen/Dense>

namespace vvt::linalg {

struct LyapunovSolution {
  Eigen::MatrixXd x;
  double residual = 0.0;            // ||equation(X)||_F / max(1, ||Q||_F)
  double condition_estimate = 0.0;  // 1 / sep estimate; large means ill-conditioned
};

// A X + X A' + Q = 0. Throws NumericalError if A has eigenvalues with lambda_i + lambda_j ~ 0.
LyapunovSolution solve_continuous_lyapunov(const Eigen::MatrixXd& a, const Eigen::MatrixXd& q);

// A X A' - X + Q = 0 (Stein). Throws NumericalError if lambda_i * lambda_j ~ 1.
LyapunovSolution solve_discrete_lyapunov(const Eigen::MatrixXd& a, const Eigen::MatrixXd& q);

// A X + X B + C = 0. Throws NumericalError if A and -B share an eigenvalue.
Eigen::MatrixXd solve_sylvester(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                const Eigen::MatrixXd& c);

}  // namespace vvt::linalg
