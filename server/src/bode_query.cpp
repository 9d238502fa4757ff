#include "bode_query.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "problem.hpp"
#include "routes_common.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/bode.hpp"

namespace vvt::server {

using nlohmann::json;

BodeGrid parse_bode_grid(const Request& request) {
  BodeGrid g;
  g.f_lo_hz = query_number(request, "f_lo_hz").value_or(g.f_lo_hz);
  g.f_hi_hz = query_number(request, "f_hi_hz").value_or(g.f_hi_hz);
  const double points = query_number(request, "points").value_or(200);
  if (!(g.f_lo_hz > 0)) throw unprocessable("f_lo_hz must be positive", "f_lo_hz");
  if (!(g.f_hi_hz > g.f_lo_hz)) throw unprocessable("f_hi_hz must exceed f_lo_hz", "f_hi_hz");
  if (points < 2 || points > 5000 || points != std::floor(points)) {
    throw unprocessable("points must be an integer in [2, 5000]", "points");
  }
  g.omega = lti::log_frequencies_rad(g.f_lo_hz, g.f_hi_hz, static_cast<int>(points));
  return g;
}

json frequencies_hz_json(const BodeGrid& grid) {
  json out = json::array();
  for (double w : grid.omega) out.push_back(w / (2 * std::numbers::pi));
  return out;
}

json bode_curve_json(const lti::StateSpace& sys, const BodeGrid& grid, std::int64_t model_id) {
  if (sys.is_discrete() && grid.f_hi_hz > 0.5 / sys.ts) {
    throw unprocessable(
        "f_hi_hz is above the Nyquist frequency of model " + std::to_string(model_id), "f_hi_hz");
  }
  const lti::Bode b = lti::bode_siso(sys, grid.omega);
  return {{"model_id", model_id},
          {"magnitude_db", std::vector<double>(b.magnitude_db.begin(), b.magnitude_db.end())},
          {"phase_deg", std::vector<double>(b.phase_deg.begin(), b.phase_deg.end())}};
}

}  // namespace vvt::server
