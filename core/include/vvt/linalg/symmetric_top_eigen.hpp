#pragma once
// All eigenvalues of a symmetric matrix, and the eigenvectors of only the largest few: the
// q-Markov Cover needs every eigenvalue of its q x q data matrix (order selection) but only the n
// eigenvectors it realizes, and accumulating all q vectors dominates the full decomposition.

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

namespace vvt::linalg {

class SymmetricTopEigen {
 public:
  // m symmetric (only its lower triangle is read), finite. NumericalError if the tridiagonal QR
  // does not converge. The eigenvalues equal SelfAdjointEigenSolver's (same scaling, same QR).
  explicit SymmetricTopEigen(const Eigen::MatrixXd& m);

  // All eigenvalues, descending.
  const Eigen::VectorXd& values() const { return values_; }

  // Orthonormal eigenvectors of values()(0 .. count-1), rows x count, by inverse iteration on the
  // tridiagonal form (re-orthogonalised within clusters, as LAPACK dstein) and back-transformed.
  // Each column's sign is fixed so that its first component above 1e-6 of its largest is
  // positive. NumericalError if an iteration breaks down.
  Eigen::MatrixXd vectors(Eigen::Index count) const;

 private:
  Eigen::Tridiagonalization<Eigen::MatrixXd> tri_;
  Eigen::VectorXd d_, e_, scaled_values_, values_;
};

}  // namespace vvt::linalg
