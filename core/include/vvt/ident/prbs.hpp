#pragma once
// Pseudo-random binary sequences (algorithms.md §1): maximal-length m-sequences from a Fibonacci
// LFSR and the inverse PRBS (alternate digits inverted), with their exact autocorrelation.

#include <vector>

#include <Eigen/Dense>

namespace vvt::ident {

// The orders the generator has taps for (algorithms.md §1.1): what plans, the CLI and the API may
// accept for a default-tap PRBS.
constexpr int kMinPrbsOrder = 6;
constexpr int kMaxPrbsOrder = 16;
constexpr bool prbs_order_supported(int order) {
  return order >= kMinPrbsOrder && order <= kMaxPrbsOrder;
}

// The primary taps of algorithms.md §1.1 for orders 6..16 (largest tap = order).
// InvalidArgument for any other order.
std::vector<int> default_prbs_taps(int order);

// One period (m = 2^order - 1) of the m-sequence b(k) = XOR_{t in taps} b(k - t), seeded with all
// ones, as levels +amplitude (b = 1) / -amplitude (b = 0). Empty taps = default_prbs_taps(order).
// InvalidArgument if the order is outside 2..30, a tap is out of 1..order, the largest tap is
// not the order, or (custom taps) the register does not run its full period m: a non-primitive
// polynomial repeats early and the sequence has none of the m-sequence properties.
Eigen::VectorXd m_sequence(int order, double amplitude = 1.0, const std::vector<int>& taps = {});

struct PrbsSpec {
  int order = 13;          // nb, m = 2^nb - 1
  double amplitude = 1.0;  // levels +-amplitude
  int hold = 1;            // bit-hold multiple c: the PRBS clock is c input ticks
  int periods = 1;         // whole periods of the inverse PRBS (2m digits each)
};

// m = 2^order - 1.
int prbs_length(int order);

// Inverse PRBS u(k) = (-1)^k s(k mod m) over 2m digits, each digit held `hold` ticks, repeated
// `periods` times: 2 m hold periods samples. Mean over a period is exactly zero.
Eigen::VectorXd inverse_prbs(const PrbsSpec& spec);

// Exact periodic autocorrelation R(lag) = (1/L) sum_k u(k) u(k + lag) of inverse_prbs(spec) over
// one period L = 2 m hold (any integer lag; periodic). For hold = 1: a^2 at 0, -a^2 at m, and
// (-1)^(lag+1) a^2/m otherwise; a held sequence interpolates linearly between multiples of hold.
double inverse_prbs_autocorrelation(const PrbsSpec& spec, long lag);

// Numerical periodic autocorrelation of one period x (length L): R(tau), tau = 0..L-1.
Eigen::VectorXd periodic_autocorrelation(const Eigen::VectorXd& x);

}  // namespace vvt::ident
