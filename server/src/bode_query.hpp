#pragma once
// The Bode routes' shared part (GET /families/{id}/bode, GET /models/{id}/bode): the frequency
// grid from the query, and one model's curve on it.

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "http_message.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::server {

struct BodeGrid {
  double f_lo_hz = 0.1;
  double f_hi_hz = 50.0;
  std::vector<double> omega;  // rad/s, log-spaced
};

// f_lo_hz (default 0.1), f_hi_hz (default 50), points (default 200, 2..5000); 422 naming the
// parameter otherwise.
BodeGrid parse_bode_grid(const Request& request);
nlohmann::json frequencies_hz_json(const BodeGrid& grid);
// {"model_id", "magnitude_db", "phase_deg"} of a SISO system; 422 naming f_hi_hz when the grid
// reaches above a discrete model's Nyquist frequency.
nlohmann::json bode_curve_json(const lti::StateSpace& sys, const BodeGrid& grid,
                               std::int64_t model_id);

}  // namespace vvt::server
