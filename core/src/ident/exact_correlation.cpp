// Exact correlation of an anti-periodic (inverse PRBS) excitation with the output: the Markov
// parameters by deconvolution over whole periods (algorithms.md §2.2).
#include "vvt/ident/markov_estimation.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <string>

#include "vvt/error.hpp"

namespace vvt::ident {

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

bool operating_point_cancels(int stride, long count, int m) {
  return m > 0 && stride > 0 && stride % 2 == 1 && std::gcd(stride, m) == 1 && count > 0 &&
         count % (2L * m) == 0;
}

ExactCorrelationFit exact_correlation_fit(const Eigen::VectorXd& excitation, int m,
                                          double amplitude, const Eigen::VectorXi& ticks,
                                          const Eigen::VectorXd& y, std::optional<double> y_op,
                                          int lags) {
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
  const double n = static_cast<double>(count);
  const double a2 = amplitude * amplitude;
  const double alpha = a2 * (1.0 + 1.0 / m);  // C = alpha (I - s s' / (m + 1)), s_l = (-1)^l
  const auto sign = [](long i) { return i % 2 == 0 ? 1.0 : -1.0; };
  ExactCorrelationFit out;
  if (y_op) {
    // Known operating point: the full m-lag deconvolution, f = C^-1 R = (R + s s'R) / alpha.
    const Eigen::VectorXd yd = y.array() - *y_op;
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
    r /= n;
    // S = sum_l (-1)^l R(l) over all m lags, from w(k) = sum_l (-1)^l e(k - l) = (-1)^k w(0).
    double w0 = 0.0;
    for (long l = 0; l < m; ++l) w0 += sign(l) * anti_periodic(excitation, m, -l);
    double s = 0.0;
    for (Eigen::Index j = 0; j < count; ++j) s += sign(ticks(j)) * yd(j);
    s *= w0 / n;
    out.f.resize(lags);
    for (int tau = 0; tau < lags; ++tau) out.f(tau) = (r(tau) + sign(tau) * s) / alpha;
    out.offset = *y_op;
    out.condition = m + 1.0;
    return out;
  }
  // Unknown operating point: the bordered normal equations of y = c + sum_{l<L} f_l e(k - l).
  // R(tau) = mean y e(k - tau), ubar(tau) = mean e(k - tau), ybar = mean y, over the instants.
  const int L = lags;
  Eigen::VectorXd r = Eigen::VectorXd::Zero(L), ubar = Eigen::VectorXd::Zero(L);
  for (Eigen::Index j = 0; j < count; ++j) {
    const long k = ticks(j);
    if (k - L + 1 >= 0) {
      const auto window = excitation.segment(k - L + 1, L).reverse();
      r.noalias() += y(j) * window;
      ubar += window;
    } else {
      for (int tau = 0; tau < L; ++tau) {
        const double e = anti_periodic(excitation, m, k - tau);
        r(tau) += y(j) * e;
        ubar(tau) += e;
      }
    }
  }
  r /= n;
  ubar /= n;
  const double ybar = y.mean();
  Eigen::VectorXd s(L);
  for (int l = 0; l < L; ++l) s(l) = sign(l);
  // C_L^-1 = (I + s s' / (m + 1 - L)) / alpha (Sherman-Morrison, s's = L).
  const double gamma = 1.0 / (m + 1.0 - L);
  const auto c_inv = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
    return (v + (gamma * s.dot(v)) * s) / alpha;
  };
  const Eigen::VectorXd w = c_inv(r), v = c_inv(ubar);
  const double schur = 1.0 - ubar.dot(v);
  out.offset_schur = schur;
  // Exact 1-norm condition of the scaled system D B D, D = diag(1/a, .., 1/a, 1) (unit diagonal
  // scale of the lag block), from its closed-form inverse (the lag block of B^-1 is
  // C_L^-1 + v v' / schur, its border -v / schur, its corner 1 / schur).
  double norm_b = 0.0, norm_inv = 0.0;
  {
    const double beta = 1.0 / (m + 1.0);
    const double lag_col = (1.0 + 1.0 / m) * ((1.0 - beta) + (L - 1) * beta);
    for (int l = 0; l < L; ++l) norm_b = std::max(norm_b, lag_col + std::abs(ubar(l)) / amplitude);
    norm_b = std::max(norm_b, ubar.cwiseAbs().sum() / amplitude + 1.0);
  }
  if (schur > 0.0) {
    for (int jc = 0; jc < L; ++jc) {
      double col = std::abs(v(jc)) * amplitude / schur;
      for (int i = 0; i < L; ++i) {
        const double entry =
            ((i == jc ? 1.0 : 0.0) + gamma * s(i) * s(jc)) / alpha + v(i) * v(jc) / schur;
        col += std::abs(entry) * a2;
      }
      norm_inv = std::max(norm_inv, col);
    }
    norm_inv = std::max(norm_inv, v.cwiseAbs().sum() * amplitude / schur + 1.0 / schur);
  }
  out.condition = schur > 0.0 ? norm_b * norm_inv : std::numeric_limits<double>::infinity();
  if (!(schur > 0.0) || !(out.condition <= kMarkovMaxCondition)) {
    throw DataError(
        "exact correlation: the operating point is not identifiable with the response at stride " +
        std::to_string(stride) + " over " + std::to_string(count) + " samples and " +
        std::to_string(L) + " of m = " + std::to_string(m) + " lags (condition estimate " +
        std::to_string(out.condition) +
        "; with all m lags one block has m equations for m + 1 unknowns, and at even N the "
        "constant is the alternating sum of the lag regressors): estimate fewer lags than m or "
        "give the measured operating point");
  }
  out.offset = (ybar - ubar.dot(w)) / schur;
  out.offset_estimated = true;
  out.f = w - out.offset * v;
  return out;
}

Eigen::VectorXd exact_correlation_markov(const Eigen::VectorXd& excitation, int m, double amplitude,
                                         const Eigen::VectorXi& ticks, const Eigen::VectorXd& y,
                                         std::optional<double> y_op, int lags) {
  return exact_correlation_fit(excitation, m, amplitude, ticks, y, y_op, lags).f;
}

}  // namespace vvt::ident
