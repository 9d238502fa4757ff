#include "vvt/ident/residual_tests.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "vvt/error.hpp"

namespace vvt::ident {

double normal_quantile(double p) {
  if (!(p > 0.0 && p < 1.0)) throw InvalidArgument("normal_quantile: p must be in (0, 1)");
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                                 -2.759285104469687e+02, 1.383577518672690e+02,
                                 -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                                 -1.556989798598866e+02, 6.680131188771972e+01,
                                 -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                                 -2.400758277161838e+00, -2.549732539343734e+00,
                                 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                                 2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double p_low = 0.02425;
  if (p < p_low || p > 1.0 - p_low) {
    const double q = std::sqrt(-2.0 * std::log(p < p_low ? p : 1.0 - p));
    const double x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
                     ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    return p < p_low ? x : -x;
  }
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

double chi_square_quantile(double p, int dof) {
  if (dof < 1) throw InvalidArgument("chi_square_quantile: dof must be >= 1");
  const double k = dof;
  const double h = 2.0 / (9.0 * k);
  const double t = 1.0 - h + normal_quantile(p) * std::sqrt(h);
  return k * std::max(0.0, t * t * t);
}

namespace {

void check(const Eigen::VectorXd& residual, int lags, double confidence, const char* what) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw InvalidArgument(std::string(what) + ": confidence must be in (0, 1)");
  }
  if (lags < 1 || residual.size() < 2 * lags + 2) {
    throw InvalidArgument(std::string(what) +
                          ": need lags >= 1 and at least 2 lags + 2 samples, "
                          "got " +
                          std::to_string(lags) + " lags and " + std::to_string(residual.size()) +
                          " samples");
  }
}

ResidualTest finish(ResidualTest t, double n, double confidence) {
  t.threshold = chi_square_quantile(confidence, t.lags);
  t.passed = t.statistic <= t.threshold;
  t.correlation_band = normal_quantile(0.5 * (1.0 + confidence)) / std::sqrt(n);
  return t;
}

}  // namespace

ResidualTest residual_whiteness_test(const Eigen::VectorXd& residual, int lags, double confidence) {
  check(residual, lags, confidence, "residual whiteness test");
  const Eigen::VectorXd eps = residual.array() - residual.mean();
  const auto n = eps.size();
  const double r0 = eps.squaredNorm();
  ResidualTest t;
  t.lags = lags;
  if (!(r0 > 0.0)) return finish(t, static_cast<double>(n), confidence);
  for (int k = 1; k <= lags; ++k) {
    const double rho = eps.head(n - k).dot(eps.tail(n - k)) / r0;
    t.max_abs_correlation = std::max(t.max_abs_correlation, std::abs(rho));
    t.statistic += rho * rho / static_cast<double>(n - k);
  }
  t.statistic *= static_cast<double>(n) * static_cast<double>(n + 2);
  return finish(t, static_cast<double>(n), confidence);
}

ResidualTest residual_cross_correlation_test(const Eigen::VectorXd& residual,
                                             const Eigen::VectorXi& ticks, const Eigen::VectorXd& x,
                                             int lags, double confidence) {
  check(residual, lags, confidence, "residual cross-correlation test");
  if (ticks.size() != residual.size()) {
    throw InvalidArgument("residual cross-correlation test: ticks and residual sizes differ");
  }
  const Eigen::VectorXd eps = residual.array() - residual.mean();
  const auto n = eps.size();
  const double ee = eps.squaredNorm();
  ResidualTest t;
  for (int tau = 0; tau < lags; ++tau) {
    double ex = 0.0, xx = 0.0;
    bool inside = true;
    for (Eigen::Index j = 0; j < n && inside; ++j) {
      const long i = static_cast<long>(ticks(j)) - tau;
      if (i < 0 || i >= x.size()) {
        inside = false;
        break;
      }
      ex += eps(j) * x(i);
      xx += x(i) * x(i);
    }
    if (!inside) continue;
    ++t.lags;
    if (!(ee > 0.0 && xx > 0.0)) continue;
    const double rho = ex / std::sqrt(ee * xx);
    t.max_abs_correlation = std::max(t.max_abs_correlation, std::abs(rho));
    t.statistic += rho * rho;
  }
  if (t.lags == 0) {
    throw InvalidArgument("residual cross-correlation test: no lag lies inside the input record");
  }
  t.statistic *= static_cast<double>(n);
  return finish(t, static_cast<double>(n), confidence);
}

}  // namespace vvt::ident
