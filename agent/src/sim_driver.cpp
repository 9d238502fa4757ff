#include "sim_driver.hpp"

#include <cmath>

#include "vvt/error.hpp"

namespace vvt::agent {

namespace {
constexpr double kWindUpMarginDeg = 5.0;  // measured phase = vane phase + torsional wind-up
}

SimDriver::SimDriver(const sim::OperatingPoint& op, std::uint64_t seed, double period_s,
                     const sim::PhaserParameters& params)
    : phaser_(params, op, seed) {
  substeps_ = phaser_.steps_for(period_s);
  if (substeps_ < 1 ||
      std::abs(static_cast<double>(substeps_) * params.internal_step_s - period_s) > 1e-9) {
    throw InvalidArgument("sim driver: the control period must be a whole number of steps");
  }
}

void SimDriver::tick(double command_v, std::vector<sim::CamMeasurement>& measurements) {
  phaser_.set_command(command_v);
  for (long i = 0; i < substeps_; ++i) {
    if (auto m = phaser_.step()) measurements.push_back(*m);
  }
}

bool SimDriver::restart(std::uint64_t seed) {
  phaser_ = sim::PhaserModel(phaser_.parameters(), phaser_.operating_point(), seed);
  return true;
}

void SimDriver::set_operating_point(const sim::OperatingPoint& op) {
  phaser_.set_operating_point(op);
}

double SimDriver::measurement_min_deg() const {
  return -kWindUpMarginDeg;
}
double SimDriver::measurement_max_deg() const {
  return phaser_.parameters().travel_deg + kWindUpMarginDeg;
}

}  // namespace vvt::agent
