#pragma once
// Internal to the Markov estimators (markov_least_squares.cpp): the rows they use and the
// correlation system they solve, built by lag_correlation.cpp.

#include <cstddef>
#include <vector>

#include <Eigen/Dense>

#include "vvt/ident/markov_estimation.hpp"

namespace vvt::ident::lag_correlation {

// Output instants whose whole lag window lies inside the input record, from first_sample on.
std::vector<Eigen::Index> usable_rows(const OutputInstants& in, Eigen::Index n,
                                      const LeastSquaresOptions& o);
// InvalidArgument for non-positive lags, DataError when the record is shorter than the lags.
void check_options(const LeastSquaresOptions& o, Eigen::Index n);
// DataError with fewer than twice as many usable samples as parameters.
void check_sample_count(size_t rows, Eigen::Index cols);
// The drift column's value at an output instant.
double drift_value(const OutputInstants& in, Eigen::Index j);
// Lagged (interpolated) regressors of x at the given rows, lag columns only (dense).
Eigen::MatrixXd lag_regressors(const Eigen::VectorXd& x, const OutputInstants& in,
                               const std::vector<Eigen::Index>& rows, const LeastSquaresOptions& o);

struct CorrelationSystem {
  Eigen::MatrixXd m;    // Z' Phi of the design [lags, 1, d]
  Eigen::VectorXd rhs;  // Z' y
};
CorrelationSystem correlation_system(const Eigen::VectorXd& z, const Eigen::VectorXd& x,
                                     const OutputInstants& in,
                                     const std::vector<Eigen::Index>& rows,
                                     const LeastSquaresOptions& o);

// The fit from the solved parameters theta = [h, offset, drift]; NumericalError if not finite.
MarkovFit unpack(const Eigen::VectorXd& theta, const LeastSquaresOptions& o,
                 const Eigen::VectorXd& x, const OutputInstants& in,
                 const std::vector<Eigen::Index>& rows);

}  // namespace vvt::ident::lag_correlation
