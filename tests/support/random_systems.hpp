#pragma once
// Seeded random matrices and plants for the solver and design tests and the design benchmark
// (vvt::PortableRandom: the same numbers with every standard library).

#include <Eigen/Dense>

#include "vvt/lti/state_space.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::test {

inline Eigen::MatrixXd random_matrix(int rows, int cols, unsigned seed) {
  vvt::PortableRandom gen(seed);
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) m(i, j) = gen.normal();
  }
  return m;
}

// A random stable SISO continuous plant of order n (spectral abscissa -0.5).
inline vvt::lti::StateSpace random_stable_plant(int n, unsigned seed) {
  vvt::PortableRandom gen(seed);
  vvt::lti::StateSpace g;
  g.a.resize(n, n);
  g.b.resize(n, 1);
  g.c.resize(1, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) g.a(i, j) = gen.normal();
    g.b(i, 0) = gen.normal();
    g.c(0, i) = gen.normal();
  }
  g.a -= (g.a.eigenvalues().real().maxCoeff() + 0.5) * Eigen::MatrixXd::Identity(n, n);
  g.d = Eigen::MatrixXd::Zero(1, 1);
  return g;
}

}  // namespace vvt::test
