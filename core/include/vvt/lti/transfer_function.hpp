#pragma once
// SISO rational transfer functions, coefficients in descending powers of s (or z).

#include <Eigen/Dense>

#include "vvt/lti/state_space.hpp"

namespace vvt::lti {

struct TransferFunction {
  Eigen::VectorXd num;  // b0 s^m + ... + bm
  Eigen::VectorXd den;  // a0 s^n + ... + an, a0 != 0, m <= n (proper)
  double ts = 0.0;      // as in StateSpace
};

// Strips leading zeros, checks properness and finiteness, scales den to be monic.
TransferFunction normalized(const TransferFunction& tf);

// Controllable canonical realization (order = degree of den).
StateSpace to_state_space(const TransferFunction& tf);

// SISO only. Denominator = characteristic polynomial of A (from its real Schur form), numerator
// C adj(sI - A) B + D den from the controller-Hessenberg form (orthogonal reduction; see
// transfer_function.cpp): both polynomial coefficient sets come from matrix methods.
TransferFunction to_transfer_function(const StateSpace& sys);

}  // namespace vvt::lti
