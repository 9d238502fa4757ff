#pragma once
// The simulated phaser as a bench: each tick holds the command over the control period's fine
// steps. The server may move its operating point while it runs.

#include <cstdint>

#include "driver.hpp"

namespace vvt::agent {

class SimDriver final : public Driver {
 public:
  SimDriver(const sim::OperatingPoint& op, std::uint64_t seed, double period_s,
            const sim::PhaserParameters& params = {});

  std::string_view name() const override { return "sim"; }
  void tick(double command_v, std::vector<sim::CamMeasurement>& measurements) override;
  double time_s() const override { return phaser_.time_s(); }
  sim::OperatingPoint operating_point() const override { return phaser_.operating_point(); }
  bool can_set_operating_point() const override { return true; }
  void set_operating_point(const sim::OperatingPoint& op) override;
  bool restart(std::uint64_t seed) override;
  double measurement_min_deg() const override;
  double measurement_max_deg() const override;

  // Test hook of the fault tests: from simulated time at_s on, every measurement reads `value`
  // (e.g. NaN or 90 deg), or none arrives at all (a dead sensor) when `silent`.
  void inject_sensor_fault(double at_s, double value, bool silent);

 private:
  sim::PhaserModel phaser_;
  long substeps_ = 0;
  double fault_at_s_ = -1.0;  // < 0: no fault
  bool silent_ = false;
  double fault_value_ = 0.0;
};

}  // namespace vvt::agent
