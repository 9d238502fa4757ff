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

 private:
  sim::PhaserModel phaser_;
  long substeps_ = 0;
};

}  // namespace vvt::agent
