#include "vvt/ident/residual_resonance.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "vvt/error.hpp"

namespace vvt::ident {

namespace {

constexpr int kZeroPadding = 4;  // periodogram on a grid at least 4x finer than the DFT bins

// |DFT|^2 / n of e at the normalised angle theta (rad per sample).
double periodogram_at(const Eigen::VectorXd& e, double theta) {
  std::complex<double> acc = 0.0, w = 1.0;
  const std::complex<double> step = std::polar(1.0, -theta);
  for (Eigen::Index j = 0; j < e.size(); ++j, w *= step) acc += e(j) * w;
  return std::norm(acc) / static_cast<double>(e.size());
}

}  // namespace

ResidualResonance fit_residual_resonance(const Eigen::VectorXd& residual, double slow_period_s,
                                         double fast_period_s,
                                         const ResidualResonanceOptions& options) {
  if (!(slow_period_s > 0.0) || !(fast_period_s > 0.0)) {
    throw InvalidArgument("residual resonance: sample periods must be positive");
  }
  if (!(options.line_significance > 1.0) ||
      !(options.min_damping > 0.0 && options.min_damping <= 0.5)) {
    throw InvalidArgument(
        "residual resonance: line significance must exceed 1 and the damping floor lie in (0, "
        "0.5]");
  }
  const Eigen::Index n = residual.size();
  if (n < 32) throw InvalidArgument("residual resonance: need at least 32 residual samples");
  const Eigen::VectorXd e = residual.array() - residual.mean();
  ResidualResonance out;
  out.variance = e.squaredNorm() / static_cast<double>(n);
  if (!(out.variance > 0.0)) return out;

  // Zero-padded periodogram; the band excludes DC and the slow Nyquist frequency (a line there
  // is a real pole, not a resonance, and its fast-rate frequency would be ambiguous).
  Eigen::Index padded = 1;  // a power of two: the FFT stays O(n log n) for any record length
  while (padded < kZeroPadding * n) padded *= 2;
  std::vector<double> x(static_cast<size_t>(padded), 0.0);
  for (Eigen::Index j = 0; j < n; ++j) x[static_cast<size_t>(j)] = e(j);
  std::vector<std::complex<double>> spectrum;
  Eigen::FFT<double> fft;
  fft.fwd(spectrum, x);
  const auto power = [&](Eigen::Index k) {
    return std::norm(spectrum[static_cast<size_t>(k)]) / static_cast<double>(n);
  };
  const auto lo = static_cast<Eigen::Index>(std::ceil(0.025 * static_cast<double>(padded)));
  const auto hi = static_cast<Eigen::Index>(std::floor(0.475 * static_cast<double>(padded)));
  Eigen::Index peak = lo;
  for (Eigen::Index k = lo; k <= hi; ++k) {
    if (power(k) > power(peak)) peak = k;
  }
  const double grid = 2.0 * std::numbers::pi / static_cast<double>(padded);
  // Refine the peak between its grid neighbours (golden section on the exact periodogram).
  double a = (static_cast<double>(peak) - 1.0) * grid, b = (static_cast<double>(peak) + 1.0) * grid;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  double pc = periodogram_at(e, c), pd = periodogram_at(e, d);
  for (int it = 0; it < 30; ++it) {
    if (pc > pd) {
      b = d, d = c, pd = pc, c = b - g * (b - a), pc = periodogram_at(e, c);
    } else {
      a = c, c = d, pc = pd, d = a + g * (b - a), pd = periodogram_at(e, d);
    }
  }
  const double theta = 0.5 * (a + b);
  const double peak_power = periodogram_at(e, theta);
  if (!(peak_power > options.line_significance * out.variance)) return out;

  // Damping from the half-power width of the peak (zeta = width / (2 f)), at least
  // options.min_damping.
  Eigen::Index left = peak, right = peak;
  while (left > 1 && power(left) > 0.5 * power(peak)) --left;
  while (right < padded / 2 - 1 && power(right) > 0.5 * power(peak)) ++right;
  const double width = static_cast<double>(right - left) * grid;  // rad per slow sample
  out.found = true;
  // A line of amplitude A gives |DFT|^2 = (n A / 2)^2: variance A^2 / 2 = 2 |DFT|^2 / n^2.
  out.variance = std::min(out.variance, 2.0 * peak_power / static_cast<double>(n));
  out.damping = std::clamp(width / (2.0 * theta), options.min_damping, 0.5);
  const double omega = theta / slow_period_s;  // rad/s, damped frequency
  out.frequency_hz = omega / (2.0 * std::numbers::pi);
  const double wn = omega / std::sqrt(1.0 - out.damping * out.damping);
  out.fast_radius = std::exp(-out.damping * wn * fast_period_s);
  out.fast_angle = omega * fast_period_s;
  return out;
}

Eigen::MatrixXd resonance_data_matrix(const ResidualResonance& resonance, int q) {
  if (q < 1) throw InvalidArgument("resonance data matrix: q must be positive");
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(q, q);
  if (!resonance.found) return d;
  // D = O X O' with O(i, :) = rho^i [cos(i theta), sin(i theta)] and X = variance * I.
  Eigen::MatrixXd o(q, 2);
  for (int i = 0; i < q; ++i) {
    const double scale = std::pow(resonance.fast_radius, i);
    o(i, 0) = scale * std::cos(i * resonance.fast_angle);
    o(i, 1) = scale * std::sin(i * resonance.fast_angle);
  }
  d.selfadjointView<Eigen::Lower>().rankUpdate(o, resonance.variance);
  return d.selfadjointView<Eigen::Lower>();
}

}  // namespace vvt::ident
