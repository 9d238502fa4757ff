// SymmetricTopEigen against Eigen's full SelfAdjointEigenSolver (a dense reference) and against
// what must hold exactly: M v = lambda v, orthonormal vectors (also inside clusters of equal
// eigenvalues), the sign convention, and a diagonal matrix's own eigen-pairs.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <Eigen/Eigenvalues>

#include "vvt/error.hpp"
#include "vvt/linalg/symmetric_top_eigen.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::linalg {
namespace {

Eigen::MatrixXd random_orthogonal(int n, PortableRandom& rng) {
  Eigen::MatrixXd g(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) g(i, j) = rng.normal();
  }
  return Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
}

// Q diag(lambda) Q' with a random orthogonal Q.
Eigen::MatrixXd with_spectrum(const Eigen::VectorXd& lambda, PortableRandom& rng) {
  const Eigen::MatrixXd q = random_orthogonal(static_cast<int>(lambda.size()), rng);
  const Eigen::MatrixXd m = q * lambda.asDiagonal() * q.transpose();
  return 0.5 * (m + m.transpose());
}

void check_pairs(const Eigen::MatrixXd& m, Eigen::Index count) {
  const SymmetricTopEigen top(m);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> full(m);
  const Eigen::VectorXd reference = full.eigenvalues().reverse();
  const double norm = std::max(m.norm(), 1e-300);
  ASSERT_EQ(top.values().size(), m.rows());
  EXPECT_LE((top.values() - reference).cwiseAbs().maxCoeff(), 1e-13 * norm);
  for (Eigen::Index i = 1; i < top.values().size(); ++i) {
    EXPECT_GE(top.values()(i - 1), top.values()(i));
  }
  const Eigen::MatrixXd v = top.vectors(count);
  ASSERT_EQ(v.rows(), m.rows());
  ASSERT_EQ(v.cols(), count);
  const Eigen::MatrixXd residual = m * v - v * top.values().head(count).asDiagonal();
  EXPECT_LE(residual.cwiseAbs().maxCoeff(), 1e-12 * norm);
  const Eigen::MatrixXd gram = v.transpose() * v;
  EXPECT_LE((gram - Eigen::MatrixXd::Identity(count, count)).cwiseAbs().maxCoeff(), 1e-12);
  for (Eigen::Index k = 0; k < count; ++k) {
    const double big = v.col(k).cwiseAbs().maxCoeff();
    Eigen::Index lead = 0;
    while (std::abs(v(lead, k)) < 1e-6 * big) ++lead;
    EXPECT_GT(v(lead, k), 0.0) << "column " << k;
  }
}

TEST(SymmetricTopEigen, MatchesTheFullDecompositionOnRandomMatrices) {
  PortableRandom rng(11);
  for (int n : {2, 3, 7, 40, 150}) {
    SCOPED_TRACE("n = " + std::to_string(n));
    Eigen::MatrixXd g(n, n);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) g(i, j) = rng.normal();
    }
    const Eigen::MatrixXd m = 0.5 * (g + g.transpose());
    check_pairs(m, std::min(n, 6));
    check_pairs(m, n);  // every vector, negative eigenvalues included
  }
}

TEST(SymmetricTopEigen, ClustersOfEqualEigenvaluesGiveOrthonormalVectors) {
  PortableRandom rng(12);
  Eigen::VectorXd lambda(12);
  lambda << 5, 5, 5, 2, 2, 1e-3, 0, 0, 0, 0, -1, -1;
  check_pairs(with_spectrum(lambda, rng), 6);
  check_pairs(with_spectrum(lambda, rng), 12);
}

TEST(SymmetricTopEigen, ALowRankDataMatrixKeepsItsTopPairsAccurate) {
  // As the cover's data matrices: rank 3, a cluster of (numerical) zeros far below.
  PortableRandom rng(13);
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(60);
  lambda.head(3) << 420.7, 6.71, 0.51;
  check_pairs(with_spectrum(lambda, rng), 3);
}

TEST(SymmetricTopEigen, ADiagonalMatrixIsItsOwnDecomposition) {
  Eigen::VectorXd d(5);
  d << 2.0, -1.0, 7.0, 0.5, 3.0;
  const SymmetricTopEigen top(Eigen::MatrixXd(d.asDiagonal()));
  Eigen::VectorXd sorted(5);
  sorted << 7.0, 3.0, 2.0, 0.5, -1.0;
  EXPECT_LE((top.values() - sorted).cwiseAbs().maxCoeff(), 1e-15 * 7.0);
  const Eigen::MatrixXd v = top.vectors(2);
  EXPECT_NEAR(v(2, 0), 1.0, 1e-14);  // 7 is the third axis
  EXPECT_NEAR(v(4, 1), 1.0, 1e-14);  // 3 the fifth
  EXPECT_NEAR(v.col(0).norm(), 1.0, 1e-14);
}

TEST(SymmetricTopEigen, OneByOneAndZeroMatrices) {
  const SymmetricTopEigen one(Eigen::MatrixXd::Constant(1, 1, -4.0));
  EXPECT_EQ(one.values()(0), -4.0);
  EXPECT_NEAR(std::abs(one.vectors(1)(0, 0)), 1.0, 1e-15);
  const SymmetricTopEigen zero(Eigen::MatrixXd::Zero(4, 4));
  EXPECT_EQ(zero.values().cwiseAbs().maxCoeff(), 0.0);
  const Eigen::MatrixXd v = zero.vectors(4);
  EXPECT_LE((v.transpose() * v - Eigen::MatrixXd::Identity(4, 4)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SymmetricTopEigen, RefusesWhatIsNotASymmetricFiniteMatrix) {
  EXPECT_THROW(SymmetricTopEigen(Eigen::MatrixXd::Zero(3, 2)), InvalidArgument);
  EXPECT_THROW(SymmetricTopEigen(Eigen::MatrixXd(0, 0)), InvalidArgument);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Identity(3, 3);
  nan(1, 0) = std::nan("");
  EXPECT_THROW(SymmetricTopEigen{nan}, InvalidArgument);
  const SymmetricTopEigen ok(Eigen::MatrixXd::Identity(3, 3));
  EXPECT_THROW(ok.vectors(4), InvalidArgument);
  EXPECT_THROW(ok.vectors(-1), InvalidArgument);
}

}  // namespace
}  // namespace vvt::linalg
