#include "vvt/ident/qmarkov_cover.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/SVD>

#include "vvt/error.hpp"
#include "vvt/linalg/symmetric_top_eigen.hpp"

namespace vvt::ident {

Eigen::VectorXd covariance_parameters(const Eigen::VectorXd& h, int q, double w) {
  const Eigen::Index L = h.size();
  if (q < 1 || q > L) {
    throw InvalidArgument("covariance parameters: q = " + std::to_string(q) +
                          " needs 1..L = " + std::to_string(L) + " Markov parameters");
  }
  Eigen::VectorXd r(q);
  for (int i = 0; i < q; ++i) r(i) = w * h.segment(i, L - i).dot(h.head(L - i));
  return r;
}

Eigen::MatrixXd cover_data_matrix(const Eigen::VectorXd& h, const Eigen::VectorXd& r, int q,
                                  double w) {
  if (q < 1 || h.size() < q || r.size() < q) {
    throw InvalidArgument("data matrix: need q Markov and q covariance parameters, q = " +
                          std::to_string(q));
  }
  Eigen::MatrixXd hq = Eigen::MatrixXd::Zero(q, q);
  Eigen::MatrixXd d(q, q);
  for (int i = 0; i < q; ++i) {
    for (int j = 0; j <= i; ++j) hq(i, j) = h(i - j);
    for (int j = 0; j < q; ++j) d(i, j) = r(std::abs(i - j));
  }
  Eigen::MatrixXd hh = Eigen::MatrixXd::Zero(q, q);
  hh.selfadjointView<Eigen::Lower>().rankUpdate(hq, w);
  d -= hh.selfadjointView<Eigen::Lower>();
  return 0.5 * (d + d.transpose());
}

Eigen::MatrixXd hankel_data_matrix(const Eigen::VectorXd& h, int q, double w) {
  const Eigen::Index J = h.size() - q;
  if (q < 1 || J < 1) {
    throw InvalidArgument("Hankel data matrix: need more than q = " + std::to_string(q) +
                          " Markov parameters, got " + std::to_string(h.size()));
  }
  Eigen::MatrixXd hk(q, J);
  for (int i = 0; i < q; ++i) hk.row(i) = h.segment(i + 1, J).transpose();
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(q, q);
  d.selfadjointView<Eigen::Lower>().rankUpdate(hk, w);
  return d.selfadjointView<Eigen::Lower>();
}

OrderSuggestion suggest_order(const Eigen::VectorXd& lambda, int max_order) {
  OrderSuggestion best, largest;
  if (lambda.size() == 0 || !(lambda(0) > 0.0)) return best;
  const double floor = lambda(0) * 1e3 * std::numeric_limits<double>::epsilon();
  const int top = std::min<int>(max_order, static_cast<int>(lambda.size()));
  double largest_gap = -1.0;
  for (int n = 1; n <= top; ++n) {
    if (!(lambda(n - 1) > floor)) break;
    const bool last = n == lambda.size() || !(lambda(n) > floor);
    const double gap = last ? std::numeric_limits<double>::infinity() : lambda(n - 1) / lambda(n);
    if (gap >= kOrderGapRatio) best = {n, gap};  // the largest clear gap wins
    if (gap > largest_gap) {
      largest_gap = gap;
      largest = {n, gap};
    }
    if (last) break;
  }
  return best.order > 0 ? best : largest;
}

CoverResult q_markov_cover(const Eigen::VectorXd& h, const Eigen::VectorXd& r,
                           const CoverOptions& o) {
  if (o.q < 2 || h.size() < o.q || r.size() < o.q) {
    throw DataError("q-Markov Cover: q = " + std::to_string(o.q) + " needs q >= 2 and q Markov (" +
                    std::to_string(h.size()) + ") and covariance parameters");
  }
  if (!h.allFinite() || !r.allFinite()) throw DataError("q-Markov Cover: non-finite parameters");
  return q_markov_cover_from_data_matrix(h, cover_data_matrix(h, r, o.q, o.w), o);
}

CoverResult q_markov_cover_from_data_matrix(const Eigen::VectorXd& h, const Eigen::MatrixXd& dq,
                                            const CoverOptions& o) {
  const int q = o.q;
  if (q < 2 || h.size() < q || dq.rows() != q || dq.cols() != q) {
    throw DataError("q-Markov Cover: q = " + std::to_string(q) + " needs q >= 2, q Markov (" +
                    std::to_string(h.size()) + ") parameters and a q x q data matrix");
  }
  if (!h.allFinite() || !dq.allFinite()) throw DataError("q-Markov Cover: non-finite parameters");
  CoverResult result;
  const linalg::SymmetricTopEigen eig(dq);
  result.eigenvalues = eig.values();
  result.suggestion = suggest_order(result.eigenvalues, std::min(o.max_auto_order, q - 1));
  const int n = o.order > 0 ? o.order : result.suggestion.order;
  if (n < 1) {
    throw DataError(
        "q-Markov Cover: the data matrix has no positive eigenvalue (no response to "
        "the excitation)");
  }
  if (n > q - 1) {
    throw DataError("q-Markov Cover: order " + std::to_string(n) +
                    " needs q >= " + std::to_string(n + 1) + " (q = " + std::to_string(q) + ")");
  }
  if (!(result.eigenvalues(n - 1) > 1e-13 * result.eigenvalues(0))) {
    throw DataError("q-Markov Cover: data are not identifiable at order " + std::to_string(n) +
                    " (eigenvalue " + std::to_string(n) + " of the data matrix is " +
                    std::to_string(result.eigenvalues(n - 1)) + ")");
  }
  result.order = n;
  const Eigen::MatrixXd u = eig.vectors(n);  // only the n eigenvectors the realization uses
  // P_q = U_n Lambda_n^(1/2): the observability matrix in coordinates where X = I.
  const Eigen::MatrixXd pq = u.leftCols(n) * result.eigenvalues.head(n).cwiseSqrt().asDiagonal();
  const Eigen::MatrixXd p_top = pq.topRows(q - 1);
  Eigen::MatrixXd rhs(q - 1, n + 1);
  rhs.leftCols(n) = pq.bottomRows(q - 1);
  rhs.col(n) = h.segment(1, q - 1);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(p_top, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  if (!(s(n - 1) > 1e-12 * s(0))) {
    throw NumericalError("q-Markov Cover: P_{q-1} is rank deficient (singular values " +
                         std::to_string(s(0)) + " .. " + std::to_string(s(n - 1)) +
                         "); increase q or lower the order");
  }
  const Eigen::MatrixXd ab =
      svd.matrixV() * s.cwiseInverse().asDiagonal() * svd.matrixU().transpose() * rhs;
  lti::StateSpace& m = result.model;
  m.ts = o.ts;
  m.a = ab.leftCols(n);
  m.b = ab.col(n);
  m.c = pq.row(0);
  m.d = Eigen::MatrixXd::Constant(1, 1, o.strictly_proper ? 0.0 : h(0));
  if (o.refine && h.size() > n + 1) {
    // Keep (A, C); least squares for B on h_1 .. h_{L-1} (D is h_0 or 0, decoupled).
    const Eigen::Index len = h.size() - 1;
    Eigen::MatrixXd obs(len, n);
    Eigen::RowVectorXd row = m.c;
    for (Eigen::Index i = 0; i < len; ++i) {
      obs.row(i) = row;
      row = row * m.a;
      if (!row.allFinite()) throw NumericalError("q-Markov Cover: realized A is unstable");
    }
    m.b = obs.colPivHouseholderQr().solve(h.tail(len));
  }
  const double rho = m.a.eigenvalues().cwiseAbs().maxCoeff();
  if (!std::isfinite(rho) || !(rho < 1.0) || !m.b.allFinite()) {
    throw NumericalError("q-Markov Cover: realized model is unstable (spectral radius " +
                         std::to_string(rho) + "); change q or the order");
  }
  return result;
}

}  // namespace vvt::ident
