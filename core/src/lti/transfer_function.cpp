#include "vvt/lti/transfer_function.hpp"

#include <cmath>
#include <string>

#include "eigen_balance.hpp"
#include "vvt/error.hpp"

namespace vvt::lti {

namespace {

// Drops exact leading zeros (keeps at least one coefficient).
Eigen::VectorXd strip_leading_zeros(const Eigen::VectorXd& p) {
  Eigen::Index first = 0;
  while (first + 1 < p.size() && p(first) == 0.0) ++first;
  return p.tail(p.size() - first);
}

}  // namespace

TransferFunction normalized(const TransferFunction& tf) {
  if (!std::isfinite(tf.ts) || tf.ts < 0.0) {
    throw InvalidArgument("transfer function: sample period must be >= 0 and finite");
  }
  if (tf.num.size() == 0) throw InvalidArgument("transfer function: numerator is empty");
  if (tf.den.size() == 0) throw InvalidArgument("transfer function: denominator is empty");
  if (!tf.num.allFinite())
    throw InvalidArgument("transfer function: numerator has non-finite coefficients");
  if (!tf.den.allFinite())
    throw InvalidArgument("transfer function: denominator has non-finite coefficients");
  const Eigen::VectorXd den = strip_leading_zeros(tf.den);
  if (den(0) == 0.0) throw InvalidArgument("transfer function: denominator is zero");
  const Eigen::VectorXd num = strip_leading_zeros(tf.num);
  if (num.size() > den.size()) {
    throw InvalidArgument("transfer function is improper: numerator degree " +
                          std::to_string(num.size() - 1) + " exceeds denominator degree " +
                          std::to_string(den.size() - 1));
  }
  return TransferFunction{num / den(0), den / den(0), tf.ts};
}

StateSpace to_state_space(const TransferFunction& tf) {
  const TransferFunction g = normalized(tf);
  const Eigen::Index n = g.den.size() - 1;
  // Numerator padded to n+1 coefficients: b0 s^n + ... + bn.
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n + 1);
  b.tail(g.num.size()) = g.num;
  const double d = b(0);
  StateSpace sys;
  sys.ts = g.ts;
  sys.a = Eigen::MatrixXd::Zero(n, n);
  sys.b = Eigen::MatrixXd::Zero(n, 1);
  sys.c = Eigen::MatrixXd::Zero(1, n);
  sys.d = Eigen::MatrixXd::Constant(1, 1, d);
  if (n > 0) {
    // Controllable canonical form: x1' = -a1 x1 - ... - an xn + u, x_{k+1}' = x_k.
    sys.a.row(0) = -g.den.tail(n).transpose();
    sys.a.bottomLeftCorner(n - 1, n - 1).setIdentity();
    sys.b(0, 0) = 1.0;
    sys.c.row(0) = (b.tail(n) - d * g.den.tail(n)).transpose();
  }
  validate(sys);
  return sys;
}

TransferFunction to_transfer_function(const StateSpace& sys) {
  validate(sys);
  if (!sys.is_siso()) {
    throw InvalidArgument("to_transfer_function needs a SISO system, got " +
                          std::to_string(sys.outputs()) + " outputs and " +
                          std::to_string(sys.inputs()) + " inputs");
  }
  const Eigen::Index n = sys.order();
  const double d = sys.d(0, 0);
  TransferFunction tf;
  tf.ts = sys.ts;
  if (n == 0) {
    tf.num = Eigen::VectorXd::Constant(1, d);
    tf.den = Eigen::VectorXd::Ones(1);
    return tf;
  }
  // den(s) = det(sI - A);  C adj(sI - A) B = det(sI - A + B C) - det(sI - A)  (rank-one update).
  tf.den = detail::characteristic_polynomial(sys.a);
  const Eigen::VectorXd perturbed = detail::characteristic_polynomial(sys.a - sys.b * sys.c);
  Eigen::VectorXd num = d * tf.den;
  num.tail(n) += perturbed.tail(n) - tf.den.tail(n);
  tf.num = strip_leading_zeros(num);
  return tf;
}

}  // namespace vvt::lti
