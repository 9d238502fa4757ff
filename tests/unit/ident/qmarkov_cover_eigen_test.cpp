// The cover computes all eigenvalues of the data matrix but only the top-n eigenvectors
// (tridiagonalisation, eigenvalues only, inverse iteration). Checked against the full
// SelfAdjointEigenSolver decomposition and a realization written out here from its eigenvectors:
// the eigenvalues and the realized model's Markov parameters (coordinate-free) must agree.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "vvt/ident/qmarkov_cover.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::ident {
namespace {

// Markov parameters of a stable discrete system with a few modes plus noise.
Eigen::VectorXd noisy_markov(int length, int modes, double noise, unsigned seed) {
  PortableRandom rng(seed);
  Eigen::VectorXd h = Eigen::VectorXd::Zero(length);
  for (int k = 1; k < length; ++k) {
    for (int m = 0; m < modes; ++m) {
      const double r = 0.97 - 0.08 * m, w = 0.05 + 0.35 * m;
      h(k) += (1.0 + m) * std::pow(r, k) * std::cos(w * k + 0.3 * m);
    }
    h(k) += noise * rng.normal();
  }
  return h;
}

// §3 with the full decomposition: P_q = U_n Lambda_n^(1/2), [A B] from the shifted P_q, B refined
// on all Markov parameters (as the cover's options refine = true, strictly proper).
Eigen::VectorXd reference_model_markov(const Eigen::VectorXd& h, const Eigen::MatrixXd& dq, int q,
                                       int n) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(dq);
  const Eigen::VectorXd lambda = eig.eigenvalues().reverse();
  const Eigen::MatrixXd u = eig.eigenvectors().rowwise().reverse();
  const Eigen::MatrixXd pq = u.leftCols(n) * lambda.head(n).cwiseSqrt().asDiagonal();
  const Eigen::MatrixXd a =
      pq.topRows(q - 1).completeOrthogonalDecomposition().solve(pq.bottomRows(q - 1));
  const Eigen::RowVectorXd c = pq.row(0);
  const Eigen::Index len = h.size() - 1;
  Eigen::MatrixXd obs(len, n);
  Eigen::RowVectorXd row = c;
  for (Eigen::Index i = 0; i < len; ++i) {
    obs.row(i) = row;
    row = row * a;
  }
  const Eigen::VectorXd b = obs.colPivHouseholderQr().solve(h.tail(len));
  return obs * b;  // h_1 .. h_{L-1} of the model
}

void check(const Eigen::VectorXd& h, int q, int order) {
  SCOPED_TRACE("q = " + std::to_string(q) + ", order = " + std::to_string(order));
  const Eigen::MatrixXd dq = hankel_data_matrix(h, q);
  CoverOptions o;
  o.q = q;
  o.order = order;
  o.strictly_proper = true;
  const CoverResult r = q_markov_cover_from_data_matrix(h, dq, o);
  const Eigen::VectorXd full =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(dq, Eigen::EigenvaluesOnly)
          .eigenvalues()
          .reverse();
  ASSERT_EQ(r.eigenvalues.size(), q);
  EXPECT_LE((r.eigenvalues - full).cwiseAbs().maxCoeff(), 1e-12 * full(0));
  const int n = r.order;
  const Eigen::VectorXd ref = reference_model_markov(h, dq, q, n);
  const Eigen::Index len = h.size() - 1;
  Eigen::VectorXd got(len);
  Eigen::RowVectorXd row = r.model.c;
  for (Eigen::Index i = 0; i < len; ++i) {
    got(i) = (row * r.model.b)(0, 0);
    row = row * r.model.a;
  }
  EXPECT_LE((got - ref).norm(), 1e-10 * ref.norm());
  // The eigenvector convention: C = first row of P_q has a positive first nonnegligible entry.
  for (int k = 0; k < n; ++k) EXPECT_GE(r.model.c(k), -1e-6 * std::sqrt(r.eigenvalues(k)));
}

TEST(CoverTopEigenvectors, MatchTheFullDecompositionOnNoisyData) {
  const Eigen::VectorXd h2 = noisy_markov(300, 1, 1e-3, 1);
  for (int q : {20, 60, 120}) check(h2, q, 2);
  const Eigen::VectorXd h4 = noisy_markov(300, 2, 1e-3, 2);
  for (int q : {60, 120}) {
    check(h4, q, 4);
    check(h4, q, 0);  // automatic order
  }
  const Eigen::VectorXd h6 = noisy_markov(300, 3, 1e-4, 3);
  check(h6, 90, 6);
}

TEST(CoverTopEigenvectors, EigenvaluesOfANoiseFreeLowRankMatrix) {
  // Exact rank 2: the zero eigenvalues are a tight cluster far below the top two.
  const Eigen::VectorXd h = noisy_markov(200, 1, 0.0, 4);
  check(h, 40, 2);
}

}  // namespace
}  // namespace vvt::ident
