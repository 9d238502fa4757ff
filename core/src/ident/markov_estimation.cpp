#include "vvt/ident/markov_estimation.hpp"

#include <cmath>
#include <numeric>
#include <string>

#include "vvt/error.hpp"

namespace vvt::ident {

OutputInstants place_on_grid(const Eigen::VectorXd& y_time, const Eigen::VectorXd& y, double T) {
  if (y_time.size() != y.size()) throw InvalidArgument("place_on_grid: y and y_time sizes differ");
  if (!(T > 0.0)) throw InvalidArgument("place_on_grid: period must be positive");
  OutputInstants out;
  out.tick.resize(y.size());
  out.frac.resize(y.size());
  out.y = y;
  for (Eigen::Index j = 0; j < y.size(); ++j) {
    const double ticks = y_time(j) / T;
    double k = std::floor(ticks + 1e-9);
    double frac = ticks - k;
    if (frac < 1e-9) frac = 0.0;
    out.tick(j) = static_cast<int>(k);
    out.frac(j) = frac;
  }
  return out;
}

bool uniform_on_grid(const OutputInstants& instants, int* stride) {
  const Eigen::Index n = instants.tick.size();
  if (n < 2 || (instants.frac.array() != 0.0).any()) return false;
  const int step = instants.tick(1) - instants.tick(0);
  for (Eigen::Index j = 2; j < n; ++j) {
    if (instants.tick(j) - instants.tick(j - 1) != step) return false;
  }
  if (stride) *stride = step;
  return step > 0;
}

namespace {

// e(i) of an anti-periodic sequence (e(i + m) = -e(i)) for any integer i.
double anti_periodic(const Eigen::VectorXd& e, long m, long i) {
  const long n = static_cast<long>(e.size());
  double sign = 1.0;
  while (i < 0) {
    i += m;
    sign = -sign;
  }
  while (i >= n) {
    i -= m;
    sign = -sign;
  }
  return sign * e(i);
}

}  // namespace

Eigen::VectorXd exact_correlation_markov(const Eigen::VectorXd& excitation, int m, double amplitude,
                                         const Eigen::VectorXi& ticks, const Eigen::VectorXd& y,
                                         double y_op, int lags) {
  if (m < 3 || excitation.size() < m) {
    throw DataError("exact correlation: the excitation must hold at least one PRBS period");
  }
  if (!(amplitude > 0.0)) throw DataError("exact correlation: PRBS amplitude must be positive");
  if (lags < 1 || lags > m) throw InvalidArgument("exact correlation: lags must be in 1..m");
  const Eigen::Index count = ticks.size();
  if (count != y.size()) throw InvalidArgument("exact correlation: ticks and y sizes differ");
  if (count == 0 || count % m != 0) {
    throw DataError("exact correlation needs a whole number of m = " + std::to_string(m) +
                    " output samples, got " + std::to_string(count));
  }
  const int stride = count > 1 ? ticks(1) - ticks(0) : 1;
  for (Eigen::Index j = 1; j < count; ++j) {
    if (ticks(j) - ticks(j - 1) != stride || stride < 1) {
      throw DataError("exact correlation needs output instants with one constant tick stride");
    }
  }
  if (std::gcd(stride, m) != 1) {
    throw DataError("exact correlation needs gcd(N, m) = 1; N = " + std::to_string(stride) +
                    ", m = " + std::to_string(m) + " (use least squares)");
  }
  if (ticks(count - 1) >= excitation.size() || ticks(0) < 0) {
    throw DataError("exact correlation: output instants outside the excitation record");
  }
  const Eigen::VectorXd yd = y.array() - y_op;
  Eigen::VectorXd r = Eigen::VectorXd::Zero(lags);
  for (Eigen::Index j = 0; j < count; ++j) {
    const long k = ticks(j);
    const double yk = yd(j);
    if (k - lags + 1 >= 0) {
      const auto window = excitation.segment(k - lags + 1, lags).reverse();
      r.noalias() += yk * window;
    } else {
      for (int tau = 0; tau < lags; ++tau) r(tau) += yk * anti_periodic(excitation, m, k - tau);
    }
  }
  r /= static_cast<double>(count);
  // S = sum_l (-1)^l R(l) over all m lags, from w(k) = sum_l (-1)^l e(k - l) = (-1)^k w(0).
  double w0 = 0.0;
  for (long l = 0; l < m; ++l) w0 += (l % 2 == 0 ? 1.0 : -1.0) * anti_periodic(excitation, m, -l);
  double s = 0.0;
  for (Eigen::Index j = 0; j < count; ++j) s += (ticks(j) % 2 == 0 ? 1.0 : -1.0) * yd(j);
  s *= w0 / static_cast<double>(count);
  const double scale = static_cast<double>(m) / ((m + 1.0) * amplitude * amplitude);
  Eigen::VectorXd f(lags);
  for (int tau = 0; tau < lags; ++tau) f(tau) = scale * (r(tau) + (tau % 2 == 0 ? s : -s));
  return f;
}

Eigen::VectorXd predict_from_markov(const Eigen::VectorXd& x, const Eigen::VectorXd& h,
                                    const OutputInstants& instants) {
  const Eigen::Index n = x.size(), lags = h.size();
  Eigen::VectorXd out(instants.tick.size());
  for (Eigen::Index j = 0; j < instants.tick.size(); ++j) {
    const long k = instants.tick(j);
    const double a = instants.frac(j);
    if (k < 0 || k >= n || (a > 0.0 && k + 1 >= n)) {
      throw InvalidArgument("predict_from_markov: output instant beyond the input record");
    }
    auto at = [&](long i) { return i >= 0 ? x(i) : 0.0; };
    double sum = 0.0;
    for (Eigen::Index l = 0; l < lags && l <= k + 1; ++l) {
      const double xl = a > 0.0 ? (1.0 - a) * at(k - l) + a * at(k + 1 - l) : at(k - l);
      sum += h(l) * xl;
    }
    out(j) = sum;
  }
  return out;
}

namespace {

struct Design {
  Eigen::MatrixXd phi;             // usable samples x (lags + constant [+ drift])
  Eigen::VectorXd y;               // the outputs at those samples
  std::vector<Eigen::Index> rows;  // indices into the instants
};

std::vector<Eigen::Index> usable_rows(const OutputInstants& in, Eigen::Index n,
                                      const LeastSquaresOptions& o) {
  const int max_lag = o.first_lag + o.lags - 1;
  std::vector<Eigen::Index> rows;
  for (Eigen::Index j = 0; j < in.tick.size(); ++j) {
    const long k = in.tick(j);
    if (k < o.first_sample || k - max_lag < 0) continue;
    if (in.frac(j) > 0.0 && k + 1 - o.first_lag >= n) continue;
    if (k - o.first_lag >= n) continue;
    rows.push_back(j);
  }
  return rows;
}

// Lagged (interpolated) regressors of x at the given rows, then constant and optional drift.
Eigen::MatrixXd regressors(const Eigen::VectorXd& x, const OutputInstants& in,
                           const std::vector<Eigen::Index>& rows, const LeastSquaresOptions& o) {
  const Eigen::Index cols = o.lags + 1 + (o.drift ? 1 : 0);
  Eigen::MatrixXd phi(static_cast<Eigen::Index>(rows.size()), cols);
  const double j_mid = 0.5 * static_cast<double>(in.tick.size() - 1);
  for (size_t r = 0; r < rows.size(); ++r) {
    const Eigen::Index j = rows[r];
    const long k = in.tick(j);
    const double a = in.frac(j);
    const auto row = static_cast<Eigen::Index>(r);
    // lags first_lag .. first_lag + lags - 1 read x(k - first_lag) backwards.
    const Eigen::Index start = k - o.first_lag - o.lags + 1;
    phi.row(row).head(o.lags) = x.segment(start, o.lags).reverse().transpose();
    if (a > 0.0) {
      phi.row(row).head(o.lags) *= (1.0 - a);
      phi.row(row).head(o.lags) += a * x.segment(start + 1, o.lags).reverse().transpose();
    }
    phi(row, o.lags) = 1.0;
    if (o.drift) phi(row, o.lags + 1) = (static_cast<double>(j) - j_mid) / std::max(1.0, j_mid);
  }
  return phi;
}

void check_options(const LeastSquaresOptions& o, Eigen::Index n) {
  if (o.first_lag < 0 || o.lags < 1) throw InvalidArgument("Markov fit: lags must be positive");
  if (o.first_lag + o.lags >= n) {
    throw DataError("too few samples: " + std::to_string(n) + " ticks for " +
                    std::to_string(o.first_lag + o.lags) + " Markov lags");
  }
}

MarkovFit unpack(const Eigen::VectorXd& theta, const LeastSquaresOptions& o,
                 const Eigen::MatrixXd& phi, const Eigen::VectorXd& y) {
  MarkovFit fit;
  fit.h = Eigen::VectorXd::Zero(o.first_lag + o.lags);
  fit.h.tail(o.lags) = theta.head(o.lags);
  fit.offset = theta(o.lags);
  if (o.drift) fit.drift = theta(o.lags + 1);
  fit.samples_used = static_cast<int>(y.size());
  fit.residual_rms = std::sqrt((y - phi * theta).squaredNorm() / static_cast<double>(y.size()));
  if (!theta.allFinite()) throw NumericalError("Markov fit produced non-finite parameters");
  return fit;
}

Eigen::VectorXd outputs_at(const OutputInstants& in, const std::vector<Eigen::Index>& rows) {
  Eigen::VectorXd y(static_cast<Eigen::Index>(rows.size()));
  for (size_t r = 0; r < rows.size(); ++r) y(static_cast<Eigen::Index>(r)) = in.y(rows[r]);
  return y;
}

void check_sample_count(size_t rows, Eigen::Index cols) {
  if (static_cast<Eigen::Index>(rows) < 2 * cols) {
    throw DataError("too few samples: " + std::to_string(rows) + " usable output samples for " +
                    std::to_string(cols) + " parameters (need at least twice as many)");
  }
}

// Z' Phi for lagged regressor matrices. When the rows are uniform on-grid instants k_j = k_0 + N j,
// the lag block satisfies M(i + N, l + N) = M(i, l) + z(k_0 - N - i') x(k_0 - N - l') -
// z(k_last - i') x(k_last - l') (shifting both lags by N shifts the window by one sample), so only
// the first N rows and columns are computed as products: O(N p n_s) instead of O(p^2 n_s).
Eigen::MatrixXd cross_gram(const Eigen::MatrixXd& zeta, const Eigen::MatrixXd& phi,
                           const Eigen::VectorXd& z, const Eigen::VectorXd& x,
                           const OutputInstants& in, const std::vector<Eigen::Index>& rows,
                           const LeastSquaresOptions& o) {
  const Eigen::Index p = o.lags;
  bool uniform = rows.size() >= 3;
  int stride = 0;
  if (uniform) {
    stride = in.tick(rows[1]) - in.tick(rows[0]);
    for (size_t r = 0; r < rows.size() && uniform; ++r) {
      uniform =
          in.frac(rows[r]) == 0.0 && (r == 0 || in.tick(rows[r]) - in.tick(rows[r - 1]) == stride);
    }
  }
  if (!uniform || stride < 1 || 4 * stride >= p) return zeta.transpose() * phi;
  const Eigen::Index n = stride;
  Eigen::MatrixXd m(phi.cols(), phi.cols());
  m.topRows(n).noalias() = zeta.leftCols(n).transpose() * phi;
  m.bottomRows(phi.cols() - n).leftCols(n).noalias() =
      zeta.rightCols(phi.cols() - n).transpose() * phi.leftCols(n);
  m.bottomRows(phi.cols() - p).noalias() = zeta.rightCols(phi.cols() - p).transpose() * phi;
  m.rightCols(phi.cols() - p).noalias() = zeta.transpose() * phi.rightCols(phi.cols() - p);
  const long k0 = in.tick(rows.front()) - n, k1 = in.tick(rows.back());
  // Lag index i stands for lag first_lag + i.
  Eigen::VectorXd a(p - n), b(p - n), c(p - n), d(p - n);
  for (Eigen::Index i = 0; i < p - n; ++i) {
    const long lag = o.first_lag + i;
    a(i) = z(k0 - lag);
    b(i) = x(k0 - lag);
    c(i) = z(k1 - lag);
    d(i) = x(k1 - lag);
  }
  for (Eigen::Index l = n; l < p; ++l) {
    for (Eigen::Index i = n; i < p; ++i) {
      m(i, l) = m(i - n, l - n) + a(i - n) * b(l - n) - c(i - n) * d(l - n);
    }
  }
  return m;
}

}  // namespace

MarkovFit least_squares_markov(const Eigen::VectorXd& x, const OutputInstants& instants,
                               const LeastSquaresOptions& options) {
  check_options(options, x.size());
  const auto rows = usable_rows(instants, x.size(), options);
  const Eigen::Index cols = options.lags + 1 + (options.drift ? 1 : 0);
  check_sample_count(rows.size(), cols);
  const Eigen::MatrixXd phi = regressors(x, instants, rows, options);
  const Eigen::VectorXd y = outputs_at(instants, rows);
  // Normal equations (Cholesky) on the Jacobi-scaled Gram matrix: the PRBS regressors are nearly
  // orthogonal (condition number close to 1), so this loses nothing against QR and is many times
  // faster; a rank-deficient Gram (no excitation) is caught by the pivot check below.
  const Eigen::MatrixXd gram = cross_gram(phi, phi, x, x, instants, rows, options);
  const Eigen::VectorXd scale = gram.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd scaled = scale.asDiagonal() * gram * scale.asDiagonal();
  Eigen::LDLT<Eigen::MatrixXd> ldlt(scaled);
  const Eigen::VectorXd piv = ldlt.vectorD();
  if (ldlt.info() != Eigen::Success || !(piv.minCoeff() > 1e-10 * piv.maxCoeff())) {
    throw DataError("regressors not excited: the input has too little variation to estimate " +
                    std::to_string(options.lags) + " Markov parameters");
  }
  const Eigen::VectorXd theta =
      scale.asDiagonal() * ldlt.solve(scale.asDiagonal() * (phi.transpose() * y));
  return unpack(theta, options, phi, y);
}

MarkovFit instrumental_variable_markov(const Eigen::VectorXd& x, const Eigen::VectorXd& z,
                                       const OutputInstants& instants,
                                       const LeastSquaresOptions& options) {
  if (z.size() != x.size()) throw InvalidArgument("IV Markov fit: x and z sizes differ");
  check_options(options, x.size());
  const auto rows = usable_rows(instants, x.size(), options);
  const Eigen::Index cols = options.lags + 1 + (options.drift ? 1 : 0);
  check_sample_count(rows.size(), cols);
  const Eigen::MatrixXd phi = regressors(x, instants, rows, options);
  const Eigen::MatrixXd zeta = regressors(z, instants, rows, options);
  const Eigen::VectorXd y = outputs_at(instants, rows);
  // Square correlation system (Z' Phi) theta = Z' y, columns scaled to unit norm.
  Eigen::MatrixXd m = cross_gram(zeta, phi, z, x, instants, rows, options);
  const Eigen::VectorXd rhs = zeta.transpose() * y;
  const Eigen::VectorXd col_scale = m.colwise().norm().transpose().cwiseMax(1e-300).cwiseInverse();
  m = m * col_scale.asDiagonal();
  Eigen::PartialPivLU<Eigen::MatrixXd> lu(m);
  const double rcond = lu.rcond();
  if (!(rcond > 1e-12)) {
    throw DataError("instrumental-variable equations are singular (rcond " + std::to_string(rcond) +
                    "): the excitation does not reach the input");
  }
  const Eigen::VectorXd theta = col_scale.asDiagonal() * lu.solve(rhs);
  return unpack(theta, options, phi, y);
}

}  // namespace vvt::ident
