#include "vvt/lti/state_space.hpp"

#include <cmath>
#include <string>

#include "vvt/error.hpp"
#include "vvt/linalg/describe.hpp"

namespace vvt::lti {

void validate(const StateSpace& sys) {
  const auto n = sys.a.rows();
  if (sys.a.cols() != n)
    throw InvalidArgument("A must be square, got " + linalg::describe_shape(sys.a));
  if (sys.b.rows() != n)
    throw InvalidArgument("B must have " + std::to_string(n) + " rows, got " +
                          linalg::describe_shape(sys.b));
  if (sys.c.cols() != n)
    throw InvalidArgument("C must have " + std::to_string(n) + " columns, got " +
                          linalg::describe_shape(sys.c));
  if (sys.d.rows() != sys.c.rows() || sys.d.cols() != sys.b.cols()) {
    throw InvalidArgument("D must be " + std::to_string(sys.c.rows()) + "x" +
                          std::to_string(sys.b.cols()) + ", got " + linalg::describe_shape(sys.d));
  }
  if (sys.b.cols() == 0 || sys.c.rows() == 0)
    throw InvalidArgument("system needs at least one input and output");
  if (!std::isfinite(sys.ts) || sys.ts < 0.0)
    throw InvalidArgument("sample period must be >= 0 and finite");
  if (!sys.a.allFinite() || !sys.b.allFinite() || !sys.c.allFinite() || !sys.d.allFinite()) {
    throw InvalidArgument("system matrices contain non-finite entries");
  }
}

StateSpace static_gain(const Eigen::MatrixXd& k, double ts) {
  StateSpace sys{Eigen::MatrixXd(0, 0), Eigen::MatrixXd(0, k.cols()), Eigen::MatrixXd(k.rows(), 0),
                 k, ts};
  validate(sys);
  return sys;
}

}  // namespace vvt::lti
