#pragma once
// A linear SISO plant for the loop engine: continuous (propagated exactly, ZOH, between any two
// instants, so measurements may fall off the tick grid) or discrete at the control period (then
// measurements only at ticks). It is measured at given instants by a sensor that adds noise and
// quantises to an absolute resolution.

#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Dense>

#include "vvt/loop/loop_simulation.hpp"
#include "vvt/lti/state_space.hpp"
#include "vvt/portable_random.hpp"

namespace vvt::loop {

struct Sensor {
  double quantization = 0.0;  // resolution (deg), 0: none
  double offset = 0.0;        // absolute output at y = 0: quantisation applies to y + offset
  double noise_std = 0.0;     // white Gaussian noise added before quantisation
  std::uint64_t seed = 1;
};

class LinearPlant final : public Plant {
 public:
  // `measurement_times` (s) ascending; the plant sees command - u0; it starts in state x0 with
  // `initial_command` applied. Throws InvalidArgument for a non-SISO plant, a discrete plant at
  // another period or measured off its grid, or bad times.
  LinearPlant(const lti::StateSpace& plant, double period_s, std::vector<double> measurement_times,
              const Sensor& sensor, double u0, const Eigen::VectorXd& x0, double initial_command);

  double time() const override { return static_cast<double>(tick_) * period_; }
  double output() const override { return output_with(applied_); }
  void measure_at_tick(std::vector<Measurement>& out) override;
  void advance(double command, std::vector<Measurement>& out) override;

 private:
  double output_with(double command) const {
    return (plant_.c * x_)(0, 0) + plant_.d(0, 0) * (command - u0_);
  }
  void propagate(double input, double dt);  // continuous plants: exact ZOH over dt
  Measurement measure(double t, double truth);

  lti::StateSpace plant_;
  double period_;
  std::vector<double> times_;
  std::size_t next_ = 0;
  Sensor sensor_;
  PortableRandom rng_;
  double u0_;
  Eigen::VectorXd x_;
  double applied_;
  long tick_ = 0;
  std::map<long long, lti::StateSpace> zoh_;  // continuous: exact ZOH per distinct step (ps key)
};

}  // namespace vvt::loop
