#include "vvt/linalg/describe.hpp"

#include <cmath>
#include <sstream>

namespace vvt::linalg {

std::string describe_shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

std::string describe_complex(std::complex<double> z) {
  std::ostringstream os;
  os.precision(6);
  os << z.real();
  if (z.imag() != 0.0) os << (z.imag() < 0 ? " - " : " + ") << std::abs(z.imag()) << "i";
  return os.str();
}

}  // namespace vvt::linalg
