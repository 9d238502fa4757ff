#include "vvt/lti/bode.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vvt/error.hpp"
#include "vvt/lti/analysis.hpp"

namespace vvt::lti {

Bode bode_siso(const StateSpace& sys, const std::vector<double>& omega_rad_s) {
  if (!sys.is_siso()) throw InvalidArgument("bode_siso: the system is not SISO");
  const auto n = static_cast<Eigen::Index>(omega_rad_s.size());
  Bode out{Eigen::VectorXd(n), Eigen::VectorXd(n)};
  double previous = 0.0, offset = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto g = frequency_response_siso(sys, omega_rad_s[static_cast<std::size_t>(i)]);
    const double p = std::arg(g) * 180.0 / std::numbers::pi;
    if (i > 0) {
      while (p + offset - previous > 180.0) offset -= 360.0;
      while (p + offset - previous < -180.0) offset += 360.0;
    }
    previous = p + offset;
    out.magnitude_db[i] = 20.0 * std::log10(std::max(std::abs(g), 1e-300));
    out.phase_deg[i] = previous;
  }
  return out;
}

}  // namespace vvt::lti
