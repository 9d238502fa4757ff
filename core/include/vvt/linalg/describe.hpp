#pragma once
// Text for error messages: a matrix's shape ("3x2") and a complex number ("-1.5 + 2i").

#include <complex>
#include <string>

#include <Eigen/Core>

namespace vvt::linalg {

std::string describe_shape(const Eigen::MatrixXd& m);
std::string describe_complex(std::complex<double> z);

}  // namespace vvt::linalg
