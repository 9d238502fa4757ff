#pragma once
// Time responses.

#include <Eigen/Dense>

#include "vvt/lti/state_space.hpp"

namespace vvt::lti {

// Discrete system driven by u (rows = samples, cols = inputs) from state x0 (zero if empty).
// Returns y with rows = samples, cols = outputs.
Eigen::MatrixXd simulate(const StateSpace& discrete_sys, const Eigen::MatrixXd& u,
                         const Eigen::VectorXd& x0 = Eigen::VectorXd());

// Step response (unit step on input `input`) sampled every dt seconds for `samples` samples;
// continuous systems are discretised exactly (ZOH is exact for a step). Rows = samples, cols =
// outputs.
Eigen::MatrixXd step_response(const StateSpace& sys, double dt, int samples, int input = 0);

// Impulse response / Markov parameters of a discrete SISO or MIMO system: h_0 = D, h_k = C A^{k-1}
// B. Returns a vector of ny x nu matrices.
std::vector<Eigen::MatrixXd> markov_parameters(const StateSpace& discrete_sys, int count);

}  // namespace vvt::lti
