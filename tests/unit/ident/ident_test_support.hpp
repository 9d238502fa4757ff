#pragma once
// Independent oracles for the ident tests: the paper's 5 ms closed loop built with Eigen alone
// (companion realization, ZOH via Eigen's matrix exponential), so the estimators are checked
// against arithmetic that shares no code with vvt::lti.

#include <complex>

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>

#include "reference_data.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::testing {

// Controllable canonical form of num/den (descending powers, deg num <= deg den).
inline lti::StateSpace companion(const Eigen::VectorXd& num_in, const Eigen::VectorXd& den_in) {
  const Eigen::Index n = den_in.size() - 1;
  const Eigen::VectorXd den = den_in / den_in(0);
  Eigen::VectorXd num = Eigen::VectorXd::Zero(n + 1);
  num.tail(num_in.size()) = num_in / den_in(0);
  lti::StateSpace s;
  s.a = Eigen::MatrixXd::Zero(n, n);
  s.a.row(0) = -den.tail(n).transpose();
  for (Eigen::Index i = 1; i < n; ++i) s.a(i, i - 1) = 1.0;
  s.b = Eigen::MatrixXd::Zero(n, 1);
  s.b(0, 0) = 1.0;
  s.d = Eigen::MatrixXd::Constant(1, 1, num(0));
  s.c = (num.tail(n) - num(0) * den.tail(n)).transpose();
  return s;
}

inline lti::StateSpace zoh(const lti::StateSpace& c, double ts) {
  const Eigen::Index n = c.a.rows();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n + 1, n + 1);
  m.topLeftCorner(n, n) = c.a * ts;
  m.topRightCorner(n, 1) = c.b * ts;
  const Eigen::MatrixXd e = m.exp();
  lti::StateSpace d = c;
  d.a = e.topLeftCorner(n, n);
  d.b = e.topRightCorner(n, 1);
  d.ts = ts;
  return d;
}

inline lti::StateSpace paper_plant_5ms(const std::string& name = "G_nominal_eq25") {
  const PaperTf tf = paper_model(name);
  return zoh(companion(tf.num, tf.den), 0.005);
}

// §8 item 3: H = (A - g B C, g B, (1 - g D) C, g D), g = K / (1 + K D).
inline lti::StateSpace closed_loop(const lti::StateSpace& g_d, double k) {
  const double d = g_d.d(0, 0);
  const double g = k / (1.0 + k * d);
  lti::StateSpace h = g_d;
  h.a = g_d.a - g * g_d.b * g_d.c;
  h.b = g * g_d.b;
  h.c = (1.0 - g * d) * g_d.c;
  h.d = Eigen::MatrixXd::Constant(1, 1, g * d);
  return h;
}

inline Eigen::VectorXd simulate_siso(const lti::StateSpace& s, const Eigen::VectorXd& u) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(s.a.rows());
  Eigen::VectorXd y(u.size());
  for (Eigen::Index k = 0; k < u.size(); ++k) {
    y(k) = (s.c * x)(0, 0) + s.d(0, 0) * u(k);
    x = s.a * x + s.b * u(k);
  }
  return y;
}

inline Eigen::VectorXd markov(const lti::StateSpace& s, int count) {
  Eigen::VectorXd h(count);
  h(0) = s.d(0, 0);
  Eigen::VectorXd x = s.b.col(0);
  for (int i = 1; i < count; ++i) {
    h(i) = (s.c * x)(0, 0);
    x = s.a * x;
  }
  return h;
}

inline std::complex<double> response(const lti::StateSpace& s, double omega) {
  const Eigen::Index n = s.a.rows();
  const std::complex<double> z = s.ts > 0.0 ? std::exp(std::complex<double>(0.0, omega * s.ts))
                                            : std::complex<double>(0.0, omega);
  const Eigen::MatrixXcd m =
      z * Eigen::MatrixXcd::Identity(n, n) - s.a.cast<std::complex<double>>();
  const Eigen::VectorXcd x = m.partialPivLu().solve(s.b.cast<std::complex<double>>().col(0));
  return (s.c.cast<std::complex<double>>() * x)(0, 0) + s.d(0, 0);
}

}  // namespace vvt::testing
