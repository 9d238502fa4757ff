#include "vvt/lti/simulate.hpp"

#include <cmath>
#include <string>

#include "vvt/error.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::lti {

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
