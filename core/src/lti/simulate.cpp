#include "vvt/lti/simulate.hpp"

#include <cmath>
#include <string>

#include "vvt/error.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::lti {

namespace {

// Single input and output, the identification's fit simulations: the few states in fixed-size
// Eigen types (unrolled, in registers), where dynamic matrix-vector products cost more in set-up
// than in arithmetic. Returns false when the order has no fixed-size instance.
template <int N>
void simulate_siso_fixed(const StateSpace& s, const Eigen::Ref<const Eigen::VectorXd>& u,
                         Eigen::VectorXd& x_io, Eigen::Ref<Eigen::VectorXd> y) {
  const Eigen::Matrix<double, N, N> a = s.a;
  const Eigen::Matrix<double, N, 1> b = s.b;
  const Eigen::Matrix<double, 1, N> c = s.c;
  const double d = s.d(0, 0);
  Eigen::Matrix<double, N, 1> x = x_io;
  for (Eigen::Index k = 0; k < u.size(); ++k) {
    const double uk = u(k);
    y(k) = c.dot(x) + d * uk;
    x = (a * x + b * uk).eval();
  }
  x_io = x;
}

bool simulate_siso(const StateSpace& s, const Eigen::Ref<const Eigen::VectorXd>& u,
                   Eigen::VectorXd& x, Eigen::Ref<Eigen::VectorXd> y) {
  switch (s.order()) {
    case 1:
      simulate_siso_fixed<1>(s, u, x, y);
      return true;
    case 2:
      simulate_siso_fixed<2>(s, u, x, y);
      return true;
    case 3:
      simulate_siso_fixed<3>(s, u, x, y);
      return true;
    case 4:
      simulate_siso_fixed<4>(s, u, x, y);
      return true;
    case 5:
      simulate_siso_fixed<5>(s, u, x, y);
      return true;
    case 6:
      simulate_siso_fixed<6>(s, u, x, y);
      return true;
    case 7:
      simulate_siso_fixed<7>(s, u, x, y);
      return true;
    case 8:
      simulate_siso_fixed<8>(s, u, x, y);
      return true;
    case 9:
      simulate_siso_fixed<9>(s, u, x, y);
      return true;
    default:
      return false;
  }
}

void simulate_mimo(const StateSpace& s, const Eigen::MatrixXd& u, Eigen::VectorXd& x,
                   Eigen::MatrixXd& y) {
  // Buffers reused across steps (no allocation per step); same sums as (C x + D u), (A x + B u).
  Eigen::VectorXd uk(s.inputs()), yk(s.outputs()), next(s.order());
  for (Eigen::Index k = 0; k < u.rows(); ++k) {
    uk = u.row(k).transpose();
    yk.noalias() = s.c * x;
    yk.noalias() += s.d * uk;
    y.row(k) = yk.transpose();
    next.noalias() = s.a * x;
    next.noalias() += s.b * uk;
    x.swap(next);
  }
}

}  // namespace

Eigen::MatrixXd simulate(const StateSpace& discrete_sys, const Eigen::MatrixXd& u,
                         const Eigen::VectorXd& x0) {
  validate(discrete_sys);
  const StateSpace& s = discrete_sys;
  if (!s.is_discrete())
    throw InvalidArgument("simulate: system is continuous; discretise it first (c2d)");
  if (u.cols() != s.inputs()) {
    throw InvalidArgument("simulate: input has " + std::to_string(u.cols()) +
                          " columns, the system has " + std::to_string(s.inputs()) + " inputs");
  }
  if (!u.allFinite()) throw InvalidArgument("simulate: input contains non-finite samples");
  Eigen::VectorXd x = Eigen::VectorXd::Zero(s.order());
  if (x0.size() != 0) {
    if (x0.size() != s.order()) {
      throw InvalidArgument("simulate: initial state has " + std::to_string(x0.size()) +
                            " entries, the system has " + std::to_string(s.order()) + " states");
    }
    if (!x0.allFinite()) throw InvalidArgument("simulate: initial state is not finite");
    x = x0;
  }
  Eigen::MatrixXd y(u.rows(), s.outputs());
  if (!(s.inputs() == 1 && s.outputs() == 1 && simulate_siso(s, u.col(0), x, y.col(0)))) {
    simulate_mimo(s, u, x, y);
  }
  if (!y.allFinite() || !x.allFinite()) {
    throw NumericalError("simulate: the response overflowed (unstable system over " +
                         std::to_string(u.rows()) + " samples)");
  }
  return y;
}

Eigen::MatrixXd step_response(const StateSpace& sys, double dt, int samples, int input) {
  validate(sys);
  if (!std::isfinite(dt) || dt <= 0.0)
    throw InvalidArgument("step_response: dt must be > 0 and finite");
  if (samples < 1) throw InvalidArgument("step_response: need at least one sample");
  if (input < 0 || input >= sys.inputs()) {
    throw InvalidArgument("step_response: input " + std::to_string(input) +
                          " does not exist (system has " + std::to_string(sys.inputs()) +
                          " inputs)");
  }
  StateSpace d = sys;
  int stride = 1;
  if (sys.is_discrete()) {
    // A discrete system is sampled at its own period; dt must be a whole multiple of it.
    const double ratio = dt / sys.ts;
    const double whole = std::round(ratio);
    if (whole < 1.0 || std::abs(ratio - whole) > 1e-9 * ratio) {
      throw InvalidArgument("step_response: dt = " + std::to_string(dt) +
                            " s is not a whole multiple of the period " + std::to_string(sys.ts) +
                            " s");
    }
    stride = static_cast<int>(whole);
  } else {
    d = c2d(sys, dt, Discretization::zoh);  // exact for a step input
  }
  d.b = d.b.col(input).eval();
  d.d = d.d.col(input).eval();
  const Eigen::Index total = static_cast<Eigen::Index>(samples - 1) * stride + 1;
  const Eigen::MatrixXd y = simulate(d, Eigen::MatrixXd::Ones(total, 1));
  Eigen::MatrixXd out(samples, sys.outputs());
  for (int i = 0; i < samples; ++i) out.row(i) = y.row(static_cast<Eigen::Index>(i) * stride);
  return out;
}

std::vector<Eigen::MatrixXd> markov_parameters(const StateSpace& discrete_sys, int count) {
  validate(discrete_sys);
  if (!discrete_sys.is_discrete())
    throw InvalidArgument("markov_parameters: system must be discrete");
  if (count < 0) throw InvalidArgument("markov_parameters: count must be >= 0");
  std::vector<Eigen::MatrixXd> h;
  h.reserve(static_cast<size_t>(count));
  if (count == 0) return h;
  h.push_back(discrete_sys.d);
  Eigen::MatrixXd ak_b = discrete_sys.b;  // A^{k-1} B
  for (int k = 1; k < count; ++k) {
    h.push_back(discrete_sys.c * ak_b);
    ak_b = discrete_sys.a * ak_b;
  }
  for (const auto& m : h) {
    if (!m.allFinite()) throw NumericalError("markov_parameters: overflow (unstable system)");
  }
  return h;
}

}  // namespace vvt::lti
