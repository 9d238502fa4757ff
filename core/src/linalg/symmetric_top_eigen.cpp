#include "vvt/linalg/symmetric_top_eigen.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "vvt/error.hpp"

namespace vvt::linalg {

namespace {

// (T - sigma I) v = b for the symmetric tridiagonal T = (d, e): Gaussian elimination with partial
// pivoting (LAPACK dgttrf/dgttrs); a zero pivot is replaced by `tiny` as in inverse iteration.
Eigen::VectorXd solve_shifted_tridiagonal(const Eigen::VectorXd& d, const Eigen::VectorXd& e,
                                          double sigma, double tiny, Eigen::VectorXd b) {
  const Eigen::Index n = d.size();
  Eigen::VectorXd dd = d.array() - sigma, du = e, dl = e, du2 = Eigen::VectorXd::Zero(n);
  std::vector<bool> swapped(static_cast<size_t>(n), false);
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    if (std::abs(dd(i)) >= std::abs(dl(i))) {
      if (dd(i) == 0.0) dd(i) = tiny;
      const double fact = dl(i) / dd(i);
      dl(i) = fact;
      dd(i + 1) -= fact * du(i);
    } else {
      const double fact = dd(i) / dl(i);
      dd(i) = dl(i);
      dl(i) = fact;
      const double temp = du(i);
      du(i) = dd(i + 1);
      dd(i + 1) = temp - fact * dd(i + 1);
      if (i + 2 < n) {
        du2(i) = du(i + 1);
        du(i + 1) = -fact * du(i + 1);
      }
      swapped[static_cast<size_t>(i)] = true;
    }
  }
  if (dd(n - 1) == 0.0) dd(n - 1) = tiny;
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    if (swapped[static_cast<size_t>(i)]) {
      const double temp = b(i);
      b(i) = b(i + 1);
      b(i + 1) = temp - dl(i) * b(i);
    } else {
      b(i + 1) -= dl(i) * b(i);
    }
  }
  b(n - 1) /= dd(n - 1);
  if (n > 1) b(n - 2) = (b(n - 2) - du(n - 2) * b(n - 1)) / dd(n - 2);
  for (Eigen::Index i = n - 3; i >= 0; --i) {
    b(i) = (b(i) - du(i) * b(i + 1) - du2(i) * b(i + 2)) / dd(i);
  }
  return b;
}

}  // namespace

SymmetricTopEigen::SymmetricTopEigen(const Eigen::MatrixXd& m) {
  if (m.rows() != m.cols() || m.rows() == 0) {
    throw InvalidArgument("symmetric eigenvalues: the matrix must be square and non-empty");
  }
  if (!m.allFinite()) throw InvalidArgument("symmetric eigenvalues: the matrix is not finite");
  // Scaled as SelfAdjointEigenSolver::compute does, so the eigenvalues are the same.
  double scale = m.cwiseAbs().maxCoeff();
  if (scale == 0.0) scale = 1.0;
  tri_.compute(m / scale);
  d_ = tri_.diagonal();
  e_ = tri_.subDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig;
  eig.computeFromTridiagonal(d_, e_, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) {
    throw NumericalError("symmetric eigenvalues: the tridiagonal QR did not converge");
  }
  scaled_values_ = eig.eigenvalues().reverse();
  values_ = scaled_values_ * scale;
}

Eigen::MatrixXd SymmetricTopEigen::vectors(Eigen::Index count) const {
  const Eigen::Index q = d_.size();
  if (count < 0 || count > q) {
    throw InvalidArgument("symmetric eigenvectors: asked for " + std::to_string(count) + " of " +
                          std::to_string(q));
  }
  const double off = e_.size() > 0 ? e_.cwiseAbs().maxCoeff() : 0.0;  // none for 1 x 1
  double norm = d_.cwiseAbs().maxCoeff() + 2.0 * off;
  // The zero matrix (every vector an eigenvector): the unit of the scaled matrix keeps the
  // replaced pivots finite.
  if (norm == 0.0) norm = 1.0;
  const double eps = std::numeric_limits<double>::epsilon();
  const double cluster = 1e-3 * norm;
  Eigen::MatrixXd v(q, count);
  for (Eigen::Index k = 0; k < count; ++k) {
    const double sigma = scaled_values_(k);
    // A start vector with no special alignment to any eigenvector (deterministic).
    Eigen::VectorXd x(q);
    for (Eigen::Index i = 0; i < q; ++i) {
      x(i) = 1.0 + 0.5 * std::sin(1.7 * static_cast<double>(i) + 0.3 * static_cast<double>(k));
    }
    for (int it = 0; it < 3; ++it) {
      x = solve_shifted_tridiagonal(d_, e_, sigma, eps * norm, x);
      for (Eigen::Index j = 0; j < k; ++j) {
        if (std::abs(scaled_values_(j) - sigma) < cluster) x -= v.col(j).dot(x) * v.col(j);
      }
      const double nx = x.norm();
      if (!(nx > 0.0) || !std::isfinite(nx)) {
        throw NumericalError("symmetric eigenvectors: inverse iteration broke down at vector " +
                             std::to_string(k));
      }
      x /= nx;
    }
    v.col(k) = x;
  }
  Eigen::MatrixXd out = tri_.matrixQ() * v;
  for (Eigen::Index k = 0; k < count; ++k) {
    Eigen::Index lead = 0;
    const double big = out.col(k).cwiseAbs().maxCoeff();
    while (std::abs(out(lead, k)) < 1e-6 * big) ++lead;
    if (out(lead, k) < 0.0) out.col(k) = -out.col(k);
  }
  return out;
}

}  // namespace vvt::linalg
