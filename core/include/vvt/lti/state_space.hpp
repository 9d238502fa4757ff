#pragma once
// Linear time-invariant systems in state-space form, continuous or discrete.
//   continuous:  x' = A x + B u,          y = C x + D u         (ts == 0)
//   discrete:    x(k+1) = A x(k) + B u(k), y(k) = C x(k) + D u(k) (ts  > 0, seconds)

#include <Eigen/Dense>

namespace vvt::lti {

struct StateSpace {
  Eigen::MatrixXd a;  // n x n
  Eigen::MatrixXd b;  // n x nu
  Eigen::MatrixXd c;  // ny x n
  Eigen::MatrixXd d;  // ny x nu
  double ts = 0.0;    // sample period in seconds; 0 means continuous time

  bool is_discrete() const { return ts > 0.0; }
  Eigen::Index order() const { return a.rows(); }
  Eigen::Index inputs() const { return b.cols(); }
  Eigen::Index outputs() const { return c.rows(); }
  bool is_siso() const { return inputs() == 1 && outputs() == 1; }
};

// Throws vvt::InvalidArgument naming the mismatch if the matrices do not fit together, contain a
// non-finite entry, or ts is negative/non-finite. Every public function of vvt::lti calls it.
void validate(const StateSpace& sys);

// A static gain (order 0) with the given period.
StateSpace static_gain(const Eigen::MatrixXd& k, double ts = 0.0);

}  // namespace vvt::lti
