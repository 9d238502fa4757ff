#include "vvt/ident/prbs.hpp"

#include <algorithm>
#include <string>

#include "vvt/error.hpp"

namespace vvt::ident {

std::vector<int> default_prbs_taps(int order) {
  switch (order) {
    case 6:
      return {5, 6};
    case 7:
      return {4, 7};
    case 8:
      return {2, 3, 4, 8};
    case 9:
      return {5, 9};
    case 10:
      return {7, 10};
    case 11:
      return {9, 11};
    case 12:
      return {6, 8, 11, 12};
    case 13:
      return {9, 10, 12, 13};
    case 14:
      return {4, 8, 13, 14};
    case 15:
      return {14, 15};
    case 16:
      return {4, 13, 15, 16};
    default:
      throw InvalidArgument("PRBS order " + std::to_string(order) +
                            " has no taps in the table (orders 6..16)");
  }
}

int prbs_length(int order) {
  if (order < 2 || order > 30) {
    throw InvalidArgument("PRBS order must be in 2..30, got " + std::to_string(order));
  }
  return (1 << order) - 1;
}

Eigen::VectorXd m_sequence(int order, double amplitude, const std::vector<int>& taps_in) {
  const int m = prbs_length(order);
  const std::vector<int> taps = taps_in.empty() ? default_prbs_taps(order) : taps_in;
  if (*std::max_element(taps.begin(), taps.end()) != order) {
    throw InvalidArgument("PRBS taps: the largest tap must equal the order " +
                          std::to_string(order));
  }
  for (int t : taps) {
    if (t < 1 || t > order)
      throw InvalidArgument("PRBS tap " + std::to_string(t) + " out of range");
  }
  // history[i] holds b(k-1-i); seed: all ones (the all-zero state is forbidden).
  std::vector<unsigned char> history(static_cast<size_t>(order), 1);
  int ones = order;  // ones in the register: the state is the all-ones seed iff ones == order
  Eigen::VectorXd s(m);
  for (int k = 0; k < m; ++k) {
    unsigned char bit = 0;
    for (int t : taps) bit ^= history[static_cast<size_t>(t - 1)];
    ones += bit - history.back();
    std::rotate(history.rbegin(), history.rbegin() + 1, history.rend());  // shift right by one
    history[0] = bit;
    s(k) = bit ? amplitude : -amplitude;
    // Back at the seed before m steps: the period divides m' < m (not a primitive polynomial).
    if (ones == order && k + 1 < m) {
      throw InvalidArgument("PRBS taps do not give a maximal-length sequence for order " +
                            std::to_string(order) + ": the register repeats after " +
                            std::to_string(k + 1) + " steps, not m = " + std::to_string(m));
    }
  }
  return s;
}

Eigen::VectorXd inverse_prbs(const PrbsSpec& spec) {
  if (spec.hold < 1) throw InvalidArgument("PRBS bit-hold multiple must be >= 1");
  if (spec.periods < 1) throw InvalidArgument("PRBS number of periods must be >= 1");
  if (!(spec.amplitude > 0.0)) throw InvalidArgument("PRBS amplitude must be positive");
  const Eigen::VectorXd s = m_sequence(spec.order, spec.amplitude);
  const Eigen::Index m = s.size();
  const Eigen::Index period = 2 * m * spec.hold;
  Eigen::VectorXd u(period * spec.periods);
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    const Eigen::Index digit = (i % period) / spec.hold;  // 0 .. 2m-1
    u(i) = (digit % 2 == 0 ? 1.0 : -1.0) * s(digit % m);
  }
  return u;
}

namespace {
// R of the unheld inverse PRBS at digit lag d (periodic in 2m).
double digit_autocorrelation(long m, double a2, long d) {
  d %= 2 * m;
  if (d < 0) d += 2 * m;
  if (d == 0) return a2;
  if (d == m) return -a2;
  // (-1)^(d+1) a^2/m for 0 < |d| < m; d in (m, 2m) is -(d - m) shifted: R(d) = -R(d - m).
  const long e = d < m ? d : d - m;
  const double base = (e % 2 == 1 ? 1.0 : -1.0) * a2 / static_cast<double>(m);
  return d < m ? base : -base;
}
}  // namespace

double inverse_prbs_autocorrelation(const PrbsSpec& spec, long lag) {
  const long m = prbs_length(spec.order);
  if (spec.hold < 1) throw InvalidArgument("PRBS bit-hold multiple must be >= 1");
  const double a2 = spec.amplitude * spec.amplitude;
  const long c = spec.hold;
  long q = lag / c, rho = lag % c;
  if (rho < 0) {
    rho += c;
    q -= 1;
  }
  // Held digits overlap by (c - rho)/c at digit lag q and rho/c at q + 1.
  const double w = static_cast<double>(rho) / static_cast<double>(c);
  return (1.0 - w) * digit_autocorrelation(m, a2, q) + w * digit_autocorrelation(m, a2, q + 1);
}

Eigen::VectorXd periodic_autocorrelation(const Eigen::VectorXd& x) {
  const Eigen::Index n = x.size();
  if (n == 0) throw InvalidArgument("periodic_autocorrelation: empty sequence");
  Eigen::VectorXd r(n);
  for (Eigen::Index tau = 0; tau < n; ++tau) {
    double sum = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) sum += x(k) * x((k + tau) % n);
    r(tau) = sum / static_cast<double>(n);
  }
  return r;
}

}  // namespace vvt::ident
