#pragma once
// A test hook around any driver (sim, udp, replay): from the driver's time at_s on, every cam
// measurement reads `value` (e.g. NaN or 90 deg), or none arrives at all (a dead sensor) when
// `silent`. Everything else is the wrapped driver's. `vvt-agent --inject-fault` puts it in place
// in test builds, so that the fall-back to the PI is exercised on every kind of bench.

#include <memory>

#include "driver.hpp"

namespace vvt::agent {

class FaultInjectingDriver final : public Driver {
 public:
  FaultInjectingDriver(std::unique_ptr<Driver> inner, double at_s, double value, bool silent);

  std::string_view name() const override { return inner_->name(); }
  void tick(double command_v, std::vector<sim::CamMeasurement>& measurements) override;
  double time_s() const override { return inner_->time_s(); }
  sim::OperatingPoint operating_point() const override { return inner_->operating_point(); }
  bool can_set_operating_point() const override { return inner_->can_set_operating_point(); }
  void set_operating_point(const sim::OperatingPoint& op) override {
    inner_->set_operating_point(op);
  }
  bool restart(std::uint64_t seed) override { return inner_->restart(seed); }
  double measurement_min_deg() const override { return inner_->measurement_min_deg(); }
  double measurement_max_deg() const override { return inner_->measurement_max_deg(); }
  std::optional<std::string> exhausted() const override { return inner_->exhausted(); }

  const Driver& inner() const { return *inner_; }

 private:
  std::unique_ptr<Driver> inner_;
  double at_s_;
  double value_;
  bool silent_;
  std::vector<sim::CamMeasurement> arrived_;  // reused: no allocation per tick
};

}  // namespace vvt::agent
