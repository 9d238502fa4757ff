#pragma once
// Seeded random matrices and plants for the solver and design tests and the design benchmark
// (std::mt19937 + normal_distribution: reproducible with this standard library).

#include <random>

#include <Eigen/Dense>

#include "vvt/lti/state_space.hpp"

namespace vvt::test {

inline Eigen::MatrixXd random_matrix(int rows, int cols, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> dist(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) m(i, j) = dist(gen);
  }
  return m;
}

// A random stable SISO continuous plant of order n (spectral abscissa -0.5).
inline vvt::lti::StateSpace random_stable_plant(int n, unsigned seed) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> dist(0.0, 1.0);
  vvt::lti::StateSpace g;
  g.a.resize(n, n);
  g.b.resize(n, 1);
  g.c.resize(1, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) g.a(i, j) = dist(gen);
    g.b(i, 0) = dist(gen);
    g.c(0, i) = dist(gen);
  }
  g.a -= (g.a.eigenvalues().real().maxCoeff() + 0.5) * Eigen::MatrixXd::Identity(n, n);
  g.d = Eigen::MatrixXd::Zero(1, 1);
  return g;
}

}  // namespace vvt::test
