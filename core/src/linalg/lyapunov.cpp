// Bartels-Stewart for Lyapunov, Stein and Sylvester equations.
//
// Each equation is transformed with the real Schur form A = U S U' (S upper quasi-triangular, 1x1
// and 2x2 diagonal blocks), solved block by block by substitution, and transformed back. The small
// block systems (at most 4x4) are solved through their Kronecker form with full pivoting. Before
// solving, the spectrum is checked: the equation is singular exactly when lambda_i + mu_j = 0
// (Lyapunov/Sylvester) or lambda_i * lambda_j = 1 (Stein), and near-singular cases are refused
// instead of returning a huge, meaningless X.

#include "vvt/linalg/lyapunov.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "vvt/error.hpp"
#include "vvt/linalg/describe.hpp"

namespace vvt::linalg {

namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// Relative distance to singularity below which we refuse to solve. Eigenvalues of a defective
// matrix are only determined to about sqrt(eps), so a smaller threshold would let exactly singular
// problems (e.g. a double integrator) through as "barely solvable".
const double kSingularTol = std::sqrt(std::numeric_limits<double>::epsilon());

void require_square(const MatrixXd& m, const char* name) {
  if (m.rows() != m.cols()) {
    throw InvalidArgument(std::string(name) + " must be square, got " + describe_shape(m));
  }
  if (!m.allFinite()) throw InvalidArgument(std::string(name) + " contains non-finite entries");
}

void require_finite(const MatrixXd& m, const char* name) {
  if (!m.allFinite()) throw InvalidArgument(std::string(name) + " contains non-finite entries");
}

struct Schur {
  MatrixXd u;                // orthogonal
  MatrixXd s;                // upper quasi-triangular
  std::vector<Index> start;  // first row of each diagonal block
  std::vector<Index> size;   // 1 or 2
  std::vector<std::complex<double>> eigenvalues;
};

Schur real_schur(const MatrixXd& a) {
  Schur out;
  const Index n = a.rows();
  Eigen::RealSchur<MatrixXd> rs(a);
  if (rs.info() != Eigen::Success)
    throw NumericalError("real Schur decomposition did not converge");
  out.u = rs.matrixU();
  out.s = rs.matrixT();
  for (Index i = 0; i < n;) {
    out.start.push_back(i);
    // Eigen zeroes the subdiagonal when it deflates and splits 2x2 blocks with real eigenvalues, so
    // a non-zero subdiagonal entry marks a complex pair.
    if (i + 1 < n && out.s(i + 1, i) != 0.0) {
      const double p = 0.5 * (out.s(i, i) + out.s(i + 1, i + 1));
      const double det = out.s(i, i) * out.s(i + 1, i + 1) - out.s(i, i + 1) * out.s(i + 1, i);
      const std::complex<double> disc = std::sqrt(std::complex<double>(p * p - det));
      out.eigenvalues.push_back(p + disc);
      out.eigenvalues.push_back(p - disc);
      out.size.push_back(2);
      i += 2;
    } else {
      out.s.block(i + 1, i, n - i - 1, 1).setZero();
      out.eigenvalues.push_back(out.s(i, i));
      out.size.push_back(1);
      i += 1;
    }
  }
  return out;
}

// Diagonal blocks are at most 2x2 and their Kronecker systems at most 4x4: fixed-capacity
// matrices keep the substitution free of heap allocations.
using Block = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 2, 2>;
using KronMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;
using KronVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>;

// Solves the (at most 4x4) block system k vec(Y) = vec(rhs), column-major vec.
Block solve_small(const KronMatrix& k, const Block& rhs) {
  Eigen::FullPivLU<KronMatrix> lu(k);
  if (!lu.isInvertible()) throw NumericalError("Bartels-Stewart: singular diagonal block system");
  KronVector b(rhs.size());
  for (Index j = 0; j < rhs.cols(); ++j) {
    for (Index i = 0; i < rhs.rows(); ++i) b(j * rhs.rows() + i) = rhs(i, j);
  }
  const KronVector v = lu.solve(b);
  Block y(rhs.rows(), rhs.cols());
  for (Index j = 0; j < rhs.cols(); ++j) {
    for (Index i = 0; i < rhs.rows(); ++i) y(i, j) = v(j * rhs.rows() + i);
  }
  return y;
}

// Kronecker product a (x) b for small blocks.
KronMatrix kron(const Block& a, const Block& b) {
  KronMatrix k(a.rows() * b.rows(), a.cols() * b.cols());
  for (Index i = 0; i < a.rows(); ++i) {
    for (Index j = 0; j < a.cols(); ++j)
      k.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) = a(i, j) * b;
  }
  return k;
}

Block identity_block(Index n) {
  return Block::Identity(n, n);
}

// S Y + Y T = F, with S (m x m) and T (n x n) upper quasi-triangular.
MatrixXd sylvester_triangular(const Schur& sa, const Schur& sb, const MatrixXd& f) {
  const MatrixXd& s = sa.s;
  const MatrixXd& t = sb.s;
  const Index m = s.rows();
  MatrixXd y = MatrixXd::Zero(m, t.rows());
  for (size_t jb = 0; jb < sb.start.size(); ++jb) {
    const Index j = sb.start[jb], nj = sb.size[jb];
    MatrixXd col = f.middleCols(j, nj);
    if (j > 0) col.noalias() -= y.leftCols(j) * t.block(0, j, j, nj);  // known columns left of j
    const Block tjj = t.block(j, j, nj, nj);
    for (size_t ib = sa.start.size(); ib-- > 0;) {
      const Index i = sa.start[ib], mi = sa.size[ib];
      Block rhs = col.middleRows(i, mi);
      const Index below = m - i - mi;
      if (below > 0) rhs.noalias() -= s.block(i, i + mi, mi, below) * y.block(i + mi, j, below, nj);
      // vec(S_ii Y + Y T_jj) = (I (x) S_ii + T_jj' (x) I) vec(Y)
      const KronMatrix k = kron(identity_block(nj), s.block(i, i, mi, mi)) +
                           kron(tjj.transpose(), identity_block(mi));
      y.block(i, j, mi, nj) = solve_small(k, rhs);
    }
  }
  return y;
}

// S Y + Y S' = F, S upper quasi-triangular: columns are solved from the right.
MatrixXd lyapunov_triangular(const Schur& sc, const MatrixXd& f) {
  const MatrixXd& s = sc.s;
  const Index n = s.rows();
  MatrixXd y = MatrixXd::Zero(n, n);
  for (size_t jb = sc.start.size(); jb-- > 0;) {
    const Index j = sc.start[jb], nj = sc.size[jb];
    const Index right = n - j - nj;
    MatrixXd col = f.middleCols(j, nj);
    // (Y S')_{:,j} = sum_{l >= j} Y_l S_jl': move the known columns l > j to the right-hand side.
    if (right > 0) col.noalias() -= y.rightCols(right) * s.block(j, j + nj, nj, right).transpose();
    const Block sjj = s.block(j, j, nj, nj);
    for (size_t ib = sc.start.size(); ib-- > 0;) {
      const Index i = sc.start[ib], mi = sc.size[ib];
      Block rhs = col.middleRows(i, mi);
      const Index below = n - i - mi;
      if (below > 0) rhs.noalias() -= s.block(i, i + mi, mi, below) * y.block(i + mi, j, below, nj);
      // vec(S_ii Y + Y S_jj') = (I (x) S_ii + S_jj (x) I) vec(Y)
      const KronMatrix k =
          kron(identity_block(nj), s.block(i, i, mi, mi)) + kron(sjj, identity_block(mi));
      y.block(i, j, mi, nj) = solve_small(k, rhs);
    }
  }
  return y;
}

// S Y S' - Y = F, S upper quasi-triangular: columns are solved from the right.
MatrixXd stein_triangular(const Schur& sc, const MatrixXd& f) {
  const MatrixXd& s = sc.s;
  const Index n = s.rows();
  MatrixXd y = MatrixXd::Zero(n, n);
  for (size_t jb = sc.start.size(); jb-- > 0;) {
    const Index j = sc.start[jb], nj = sc.size[jb];
    const Index right = n - j - nj;
    // S (Y S')_{:,j} - Y_j = F_j with (Y S')_{:,j} = Y_j S_jj' + sum_{l > j} Y_l S_jl'.
    MatrixXd col = f.middleCols(j, nj);
    if (right > 0) {
      col.noalias() -= s * (y.rightCols(right) * s.block(j, j + nj, nj, right).transpose());
    }
    const Block sjj = s.block(j, j, nj, nj);
    for (size_t ib = sc.start.size(); ib-- > 0;) {
      const Index i = sc.start[ib], mi = sc.size[ib];
      Block rhs = col.middleRows(i, mi);
      const Index below = n - i - mi;
      if (below > 0) {
        rhs.noalias() -=
            (s.block(i, i + mi, mi, below) * y.block(i + mi, j, below, nj)) * sjj.transpose();
      }
      // vec(S_ii Y S_jj' - Y) = (S_jj (x) S_ii - I) vec(Y)
      const KronMatrix k =
          kron(sjj, s.block(i, i, mi, mi)) - KronMatrix::Identity(mi * nj, mi * nj);
      y.block(i, j, mi, nj) = solve_small(k, rhs);
    }
  }
  return y;
}

// Smallest |lambda_i + mu_j| over the two spectra, and the pair attaining it.
// ||equation(X)||_F over the norm of its terms: a backward error, independent of the data's scale.
double relative_residual(const MatrixXd& equation, double terms) {
  return equation.norm() / std::max(terms, std::numeric_limits<double>::min());
}

struct Closest {
  double distance = std::numeric_limits<double>::infinity();
  std::complex<double> lambda, mu;
};

Closest closest_sum(const std::vector<std::complex<double>>& l,
                    const std::vector<std::complex<double>>& m) {
  Closest c;
  for (const auto& a : l) {
    for (const auto& b : m) {
      const double d = std::abs(a + b);
      if (d < c.distance) c = {d, a, b};
    }
  }
  return c;
}

bool is_symmetric(const MatrixXd& q) {
  return (q - q.transpose()).norm() <=
         1e3 * std::numeric_limits<double>::epsilon() * std::max(1.0, q.norm());
}

void symmetrize_if(bool symmetric, MatrixXd& x) {
  if (symmetric) x = 0.5 * (x + x.transpose()).eval();
}

}  // namespace

LyapunovSolution solve_continuous_lyapunov(const MatrixXd& a, const MatrixXd& q) {
  require_square(a, "Lyapunov: A");
  require_square(q, "Lyapunov: Q");
  if (q.rows() != a.rows())
    throw InvalidArgument("Lyapunov: Q must be " + describe_shape(a) + ", got " +
                          describe_shape(q));
  LyapunovSolution out;
  const Index n = a.rows();
  if (n == 0) return {MatrixXd(0, 0), 0.0, 0.0};
  const Schur sc = real_schur(a);
  const Closest c = closest_sum(sc.eigenvalues, sc.eigenvalues);
  const double scale = std::max(a.norm(), std::numeric_limits<double>::min());
  if (c.distance <= kSingularTol * scale) {
    throw NumericalError("Lyapunov equation A X + X A' + Q = 0 is (nearly) singular: eigenvalues " +
                         describe_complex(c.lambda) + " and " + describe_complex(c.mu) +
                         " of A sum to ~0 (A has a mode on or symmetric about the imaginary axis)");
  }
  const MatrixXd f = -(sc.u.transpose() * q * sc.u);
  const MatrixXd y = lyapunov_triangular(sc, f);
  out.x = sc.u * y * sc.u.transpose();
  symmetrize_if(is_symmetric(q), out.x);
  {
    const MatrixXd ax = a * out.x;
    out.residual = relative_residual(ax + ax.transpose() + q, 2.0 * ax.norm() + q.norm());
  }
  // Lower bounds on 1/sep: the inverse of the smallest eigenvalue of the operator, and the
  // amplification ||X|| / ||Q|| observed on this right-hand side.
  out.condition_estimate = std::max(1.0 / c.distance, q.norm() > 0 ? out.x.norm() / q.norm() : 0.0);
  if (!out.x.allFinite()) throw NumericalError("Lyapunov equation: solution is not finite");
  return out;
}

LyapunovSolution solve_discrete_lyapunov(const MatrixXd& a, const MatrixXd& q) {
  require_square(a, "Stein: A");
  require_square(q, "Stein: Q");
  if (q.rows() != a.rows())
    throw InvalidArgument("Stein: Q must be " + describe_shape(a) + ", got " + describe_shape(q));
  LyapunovSolution out;
  const Index n = a.rows();
  if (n == 0) return {MatrixXd(0, 0), 0.0, 0.0};
  const Schur sc = real_schur(a);
  // Singular iff lambda_i lambda_j = 1; the operator eigenvalues are lambda_i lambda_j - 1.
  double distance = std::numeric_limits<double>::infinity();
  std::complex<double> li, lj;
  for (const auto& x : sc.eigenvalues) {
    for (const auto& y : sc.eigenvalues) {
      const double d = std::abs(x * y - 1.0);
      if (d < distance) distance = d, li = x, lj = y;
    }
  }
  // Eigenvalue errors are ~eps ||A|| (more for defective ones), so lambda_i lambda_j is known to
  // about rho(A) ||A|| eps; scaling by ||A||^2 instead would refuse well-posed closed loops with
  // large gains.
  double rho = 0.0;
  for (const auto& x : sc.eigenvalues) rho = std::max(rho, std::abs(x));
  if (distance <= kSingularTol * std::max(1.0, rho * a.norm())) {
    throw NumericalError("Stein equation A X A' - X + Q = 0 is (nearly) singular: eigenvalues " +
                         describe_complex(li) + " and " + describe_complex(lj) +
                         " of A have product ~1 (a mode on or reciprocal about the unit circle)");
  }
  const MatrixXd f = -(sc.u.transpose() * q * sc.u);
  const MatrixXd y = stein_triangular(sc, f);
  out.x = sc.u * y * sc.u.transpose();
  symmetrize_if(is_symmetric(q), out.x);
  {
    const MatrixXd axa = a * out.x * a.transpose();
    out.residual = relative_residual(axa - out.x + q, axa.norm() + out.x.norm() + q.norm());
  }
  out.condition_estimate = std::max(1.0 / distance, q.norm() > 0 ? out.x.norm() / q.norm() : 0.0);
  if (!out.x.allFinite()) throw NumericalError("Stein equation: solution is not finite");
  return out;
}

MatrixXd solve_sylvester(const MatrixXd& a, const MatrixXd& b, const MatrixXd& c) {
  require_square(a, "Sylvester: A");
  require_square(b, "Sylvester: B");
  require_finite(c, "Sylvester: C");
  if (c.rows() != a.rows() || c.cols() != b.rows()) {
    throw InvalidArgument("Sylvester: C must be " + std::to_string(a.rows()) + "x" +
                          std::to_string(b.rows()) + ", got " + describe_shape(c));
  }
  if (a.rows() == 0 || b.rows() == 0) return MatrixXd::Zero(a.rows(), b.rows());
  const Schur sa = real_schur(a);
  const Schur sb = real_schur(b);
  const Closest cl = closest_sum(sa.eigenvalues, sb.eigenvalues);
  const double scale = std::max(a.norm() + b.norm(), std::numeric_limits<double>::min());
  if (cl.distance <= kSingularTol * scale) {
    throw NumericalError("Sylvester equation A X + X B + C = 0 is (nearly) singular: eigenvalue " +
                         describe_complex(cl.lambda) + " of A and " + describe_complex(cl.mu) +
                         " of B sum to ~0 (A and -B share an eigenvalue)");
  }
  const MatrixXd f = -(sa.u.transpose() * c * sb.u);
  const MatrixXd y = sylvester_triangular(sa, sb, f);
  MatrixXd x = sa.u * y * sb.u.transpose();
  if (!x.allFinite()) throw NumericalError("Sylvester equation: solution is not finite");
  return x;
}

}  // namespace vvt::linalg
