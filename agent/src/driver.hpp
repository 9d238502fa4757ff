#pragma once
// What the control loop needs from a bench: apply a command for one control period and hand back
// the cam measurements that arrived meanwhile. Implementations: the simulated phaser (sim), a
// real-time I/O target over UDP (udp) and the replay of a recorded experiment (replay).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vvt/sim/phaser_model.hpp"
#include "vvt/sim/phaser_parameters.hpp"

namespace vvt::agent {

class Driver {
 public:
  virtual ~Driver() = default;
  virtual std::string_view name() const = 0;
  // Holds command_v for one control period; appends the measurements (times on the driver's
  // clock, s) that arrived during it. Must not block beyond the period.
  virtual void tick(double command_v, std::vector<sim::CamMeasurement>& measurements) = 0;
  virtual double time_s() const = 0;
  virtual sim::OperatingPoint operating_point() const = 0;
  virtual bool can_set_operating_point() const { return false; }
  // Only where can_set_operating_point(); takes effect from the next tick.
  virtual void set_operating_point(const sim::OperatingPoint&) {}
  // Simulated benches start again from rest (phase 0, command 0) with this seed, so that a seeded
  // experiment is reproducible; returns false where that is not possible (a real bench).
  virtual bool restart(std::uint64_t /*seed*/) { return false; }
  // Measurement range the guard accepts (deg): the travel plus a margin for wind-up.
  virtual double measurement_min_deg() const = 0;
  virtual double measurement_max_deg() const = 0;
  // Why the bench has no more data to give (a replay at the end of its file), if it has none: the
  // loop then ends a running experiment as stopped rather than record ticks without data.
  virtual std::optional<std::string> exhausted() const { return std::nullopt; }
};

}  // namespace vvt::agent
