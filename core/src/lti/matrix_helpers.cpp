#include "matrix_helpers.hpp"

#include <cmath>

#include "vvt/error.hpp"

namespace vvt::lti::detail {

Balanced balance(const Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  Balanced out{a, Eigen::VectorXd::Ones(n)};
  if (n < 2) return out;
  constexpr double radix = 2.0;
  constexpr double radix2 = radix * radix;
  bool converged = false;
  // Each sweep scales row/column pairs by powers of two; it terminates because every accepted
  // step reduces the (row + column) norm by at least 5 %. The cap only guards against misuse.
  for (int sweep = 0; sweep < 100 && !converged; ++sweep) {
    converged = true;
    for (Eigen::Index i = 0; i < n; ++i) {
      double c = 0.0;
      double r = 0.0;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (j == i) continue;
        c += std::abs(out.a(j, i));
        r += std::abs(out.a(i, j));
      }
      if (c == 0.0 || r == 0.0) continue;
      double g = r / radix;
      double f = 1.0;
      const double s = c + r;
      while (c < g) {
        f *= radix;
        c *= radix2;
      }
      g = r * radix;
      while (c >= g) {
        f /= radix;
        c /= radix2;
      }
      if ((c + r) / f < 0.95 * s) {
        converged = false;
        out.scale(i) *= f;
        out.a.row(i) /= f;
        out.a.col(i) *= f;
      }
    }
  }
  return out;
}

Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& a) {
  if (a.rows() == 0) return Eigen::VectorXcd(0);
  Eigen::EigenSolver<Eigen::MatrixXd> solver(balance(a).a, false);
  if (solver.info() != Eigen::Success) {
    throw NumericalError("eigenvalue computation (real Schur QR iteration) did not converge");
  }
  return solver.eigenvalues();
}

Eigen::VectorXd poly_multiply(const Eigen::VectorXd& p, const Eigen::VectorXd& q) {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(p.size() + q.size() - 1);
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    for (Eigen::Index j = 0; j < q.size(); ++j) r(i + j) += p(i) * q(j);
  }
  return r;
}

Eigen::VectorXd characteristic_polynomial(const Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  Eigen::VectorXd poly = Eigen::VectorXd::Ones(1);
  if (n == 0) return poly;
  Eigen::RealSchur<Eigen::MatrixXd> schur(balance(a).a, false);
  if (schur.info() != Eigen::Success) {
    throw NumericalError("real Schur decomposition did not converge");
  }
  const Eigen::MatrixXd& t = schur.matrixT();
  Eigen::Index i = 0;
  while (i < n) {
    if (i + 1 < n && t(i + 1, i) != 0.0) {
      // 2x2 block: s^2 - trace s + det.
      Eigen::Vector3d quad(1.0, -(t(i, i) + t(i + 1, i + 1)),
                           t(i, i) * t(i + 1, i + 1) - t(i, i + 1) * t(i + 1, i));
      poly = poly_multiply(poly, quad);
      i += 2;
    } else {
      poly = poly_multiply(poly, Eigen::Vector2d(1.0, -t(i, i)));
      i += 1;
    }
  }
  return poly;
}

}  // namespace vvt::lti::detail
