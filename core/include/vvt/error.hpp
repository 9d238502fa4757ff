#pragma once
// Errors raised by vvt_core. Numerics never return NaN to signal failure: they throw one of these,
// with a message that says what went wrong and, where it helps, what to change.

#include <stdexcept>
#include <string>
#include <utility>

namespace vvt {

// Inputs of the wrong shape or out of their domain (non-square A, negative period, ...).
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A well-formed problem that has no (reliable) numerical answer: no real matrix logarithm,
// a Riccati equation with no stabilising solution, a singular or badly conditioned matrix, ...
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A solver finished, but its own residual shows the answer does not satisfy its equation to the
// accuracy the caller requires (the threshold is the caller's, relative to the data's norm). The
// caller reports it as such, not as a result; `quantity` names the equation.
class InaccurateSolution : public NumericalError {
 public:
  InaccurateSolution(std::string quantity, double residual, double limit,
                     const std::string& message)
      : NumericalError(message),
        quantity_(std::move(quantity)),
        residual_(residual),
        limit_(limit) {}
  const std::string& quantity() const { return quantity_; }
  double residual() const { return residual_; }
  double limit() const { return limit_; }

 private:
  std::string quantity_;
  double residual_, limit_;
};

// Data that cannot support the requested estimate (no excitation, too few samples, ...).
class DataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A long computation stopped because its caller's stop_requested callback said so (a cancelled
// job). Not a NumericalError: no fallback may catch it and carry on.
class Cancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace vvt
