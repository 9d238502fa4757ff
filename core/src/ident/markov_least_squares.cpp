// Least-squares and instrumental-variable Markov estimators over the output instants
// (algorithms.md §2.4): the normal equations where the scaled Gram matrix is well conditioned,
// QR otherwise; IV by LU, its rcond always reported.
#include "vvt/ident/markov_estimation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "lag_correlation.hpp"
#include "vvt/error.hpp"

namespace vvt::ident {

MarkovFit least_squares_markov(const Eigen::VectorXd& x, const OutputInstants& instants,
                               const LeastSquaresOptions& options) {
  lag_correlation::check_options(options, x.size());
  const auto rows = lag_correlation::usable_rows(instants, x.size(), options);
  const Eigen::Index cols = options.lags + 1 + (options.drift ? 1 : 0);
  lag_correlation::check_sample_count(rows.size(), cols);
  const std::string not_excited =
      "regressors not excited: the input has too little variation "
      "to estimate " +
      std::to_string(options.lags) + " Markov parameters";
  {
    // Fast path: Cholesky of the Jacobi-scaled Gram matrix. The inverse PRBS regressors are
    // nearly orthogonal, and then this is as accurate as QR; the rcond estimate decides.
    lag_correlation::CorrelationSystem sys =
        lag_correlation::correlation_system(x, x, instants, rows, options);
    const Eigen::VectorXd scale = sys.m.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    Eigen::MatrixXd& scaled = sys.m;  // scaled and factored in place (no copies of the 301 x 301)
    scaled = scale.asDiagonal() * scaled * scale.asDiagonal();
    const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(scaled);
    if (llt.info() == Eigen::Success) {
      const double rcond = llt.rcond();  // 1-norm estimate, O(n^2) on the factor
      if (rcond > 0.0 && 1.0 / rcond <= kNormalEquationsMaxCondition) {
        const Eigen::VectorXd theta = scale.asDiagonal() * llt.solve(scale.asDiagonal() * sys.rhs);
        MarkovFit fit = lag_correlation::unpack(theta, options, x, instants, rows);
        fit.condition = std::sqrt(1.0 / rcond);  // kappa(Phi) = sqrt(kappa(Phi' Phi))
        fit.solver = "normal-equations";
        return fit;
      }
    }
  }
  // QR of the dense regressor matrix [lags, 1, d], columns scaled to unit norm.
  Eigen::MatrixXd phi(static_cast<Eigen::Index>(rows.size()), cols);
  phi.leftCols(options.lags) = lag_correlation::lag_regressors(x, instants, rows, options);
  Eigen::VectorXd y(phi.rows());
  for (size_t r = 0; r < rows.size(); ++r) {
    const auto i = static_cast<Eigen::Index>(r);
    phi(i, options.lags) = 1.0;
    if (options.drift) phi(i, options.lags + 1) = lag_correlation::drift_value(instants, rows[r]);
    y(i) = instants.y(rows[r]);
  }
  const Eigen::VectorXd col_scale =
      phi.colwise().norm().transpose().cwiseMax(1e-300).cwiseInverse();
  phi = phi * col_scale.asDiagonal();
  const Eigen::ColPivHouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(phi);
  const Eigen::VectorXd r_diag = qr.matrixR().diagonal().cwiseAbs();
  const double condition = r_diag.maxCoeff() / std::max(r_diag.minCoeff(), 1e-300);
  if (qr.rank() < cols || !(condition <= kMarkovMaxCondition)) {
    throw DataError(not_excited + " (condition estimate " + std::to_string(condition) + ")");
  }
  const Eigen::VectorXd theta = col_scale.asDiagonal() * qr.solve(y);
  MarkovFit fit = lag_correlation::unpack(theta, options, x, instants, rows);
  fit.condition = condition;  // |R_11| / |R_nn| of the pivoted QR: a lower bound on kappa(Phi)
  fit.solver = "qr";
  return fit;
}

MarkovFit instrumental_variable_markov(const Eigen::VectorXd& x, const Eigen::VectorXd& z,
                                       const OutputInstants& instants,
                                       const LeastSquaresOptions& options) {
  if (z.size() != x.size()) throw InvalidArgument("IV Markov fit: x and z sizes differ");
  lag_correlation::check_options(options, x.size());
  const auto rows = lag_correlation::usable_rows(instants, x.size(), options);
  const Eigen::Index cols = options.lags + 1 + (options.drift ? 1 : 0);
  lag_correlation::check_sample_count(rows.size(), cols);
  // Square correlation system (Z' Phi) theta = Z' y, columns scaled to unit norm.
  lag_correlation::CorrelationSystem sys =
      lag_correlation::correlation_system(z, x, instants, rows, options);
  Eigen::MatrixXd& m = sys.m;
  const Eigen::VectorXd col_scale = m.colwise().norm().transpose().cwiseMax(1e-300).cwiseInverse();
  m = m * col_scale.asDiagonal();
  // Double-precision LU, always: its rcond is the reported condition and the refusal test (a
  // single-precision solve that converged used to skip both).
  const Eigen::PartialPivLU<Eigen::Ref<Eigen::MatrixXd>> lu(m);  // in place
  const double rcond = lu.rcond();
  if (!(rcond > 1.0 / kMarkovMaxCondition)) {
    throw DataError("instrumental-variable equations are singular (rcond " + std::to_string(rcond) +
                    "): the excitation does not reach the input");
  }
  const Eigen::VectorXd theta = col_scale.asDiagonal() * lu.solve(sys.rhs);
  MarkovFit fit = lag_correlation::unpack(theta, options, x, instants, rows);
  fit.condition = 1.0 / rcond;
  fit.solver = "lu";
  return fit;
}

}  // namespace vvt::ident
