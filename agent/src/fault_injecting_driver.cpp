#include "fault_injecting_driver.hpp"

#include <utility>

namespace vvt::agent {

FaultInjectingDriver::FaultInjectingDriver(std::unique_ptr<Driver> inner, double at_s, double value,
                                           bool silent)
    : inner_(std::move(inner)), at_s_(at_s), value_(value), silent_(silent) {}

void FaultInjectingDriver::tick(double command_v, std::vector<sim::CamMeasurement>& measurements) {
  arrived_.clear();
  inner_->tick(command_v, arrived_);
  for (auto m : arrived_) {
    const bool fault = m.time_s >= at_s_;
    if (fault && silent_) continue;
    if (fault) m.phase_deg = value_;
    measurements.push_back(m);
  }
}

}  // namespace vvt::agent
