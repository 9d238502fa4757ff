#include "vvt/lti/transfer_function.hpp"

#include <cmath>
#include <string>

#include "matrix_helpers.hpp"
#include "vvt/error.hpp"

namespace vvt::lti {

namespace {

// Drops exact leading zeros (keeps at least one coefficient).
Eigen::VectorXd strip_leading_zeros(const Eigen::VectorXd& p) {
  Eigen::Index first = 0;
  while (first + 1 < p.size() && p(first) == 0.0) ++first;
  return p.tail(p.size() - first);
}

// Coefficients (n+1, descending, leading one zero) of C adj(sI - A) B for a SISO system of order n.
// Orthogonal reduction to controller-Hessenberg form: balance A (diagonal, exact), reflect B onto
// beta e1, reduce A to upper Hessenberg H keeping e1 fixed. For upper Hessenberg H the first column
// of adj(sI - H) is  adj_i1 = (h21 h32 ... h_{i,i-1}) det(sI - H[i+1.., i+1..]),  so
//   C adj(sI - A) B = beta sum_i c_i (prod_{k<i} h_{k+1,k}) det(sI - H[i+1.., i+1..]).
// Every term is a product of well-determined factors, unlike the rank-one identity
// det(sI - A + BC) - det(sI - A), which cancels badly when ||BC|| >> ||A||.
Eigen::VectorXd numerator_of_strictly_proper_part(const StateSpace& sys) {
  const Eigen::Index n = sys.order();
  const detail::Balanced bal = detail::balance(sys.a);
  Eigen::VectorXd b = sys.b.col(0).cwiseQuotient(bal.scale);
  Eigen::RowVectorXd c = sys.c.row(0).cwiseProduct(bal.scale.transpose());
  Eigen::MatrixXd a = bal.a;
  const double beta = b.norm();
  Eigen::VectorXd num = Eigen::VectorXd::Zero(n + 1);
  if (beta == 0.0 || c.norm() == 0.0) return num;
  // Householder reflection P (symmetric, orthogonal) with P b = beta e1.
  Eigen::VectorXd v = b;
  v(0) -= beta;
  if (v.squaredNorm() > 0.0) {
    const Eigen::MatrixXd p =
        Eigen::MatrixXd::Identity(n, n) - 2.0 * v * v.transpose() / v.squaredNorm();
    a = p * a * p;
    c = c * p;
  }
  // Householder Hessenberg reduction: Q = diag(1, Q2), so Q' (beta e1) = beta e1.
  const Eigen::HessenbergDecomposition<Eigen::MatrixXd> hess(a);
  const Eigen::MatrixXd h = hess.matrixH();
  const Eigen::MatrixXd q = hess.matrixQ();
  c = c * q;
  double chain = beta;  // beta * h21 * ... * h_{i,i-1}
  for (Eigen::Index i = 0; i < n && chain != 0.0; ++i) {
    const Eigen::Index rest = n - 1 - i;
    const Eigen::VectorXd trailing =
        detail::characteristic_polynomial(h.bottomRightCorner(rest, rest));
    num.tail(rest + 1) += (chain * c(i)) * trailing;
    if (i + 1 < n) chain *= h(i + 1, i);
  }
  return num;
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
  tf.den = detail::characteristic_polynomial(sys.a);
  tf.num = strip_leading_zeros(d * tf.den + numerator_of_strictly_proper_part(sys));
  return tf;
}

}  // namespace vvt::lti
