#pragma once
// The linear P loop of the identification experiment, for repeated evaluation: what
// run(LinearPlant, ProportionalLaw) computes without a sensor (truth = measured), from rest,
// specialised so that an optimiser can simulate it thousands of times (no allocation per tick,
// one ZOH matrix exponential per distinct measurement offset, not per event). The timing rule is
// the engine's (loop_simulation.hpp): a measurement exactly at a tick is taken before that tick's
// command and used by it; one inside a period is taken with that period's command applied and used
// from the next tick on. tests/unit/loop checks it against run() at and off the tick grid.

#include <vector>

#include <Eigen/Dense>

#include "vvt/lti/state_space.hpp"

namespace vvt::loop {

// When the engine takes a measurement at time t (s from the first tick, period T): at tick k
// (t == k T exactly, as the engine compares it) or inside period k (k T < t < (k + 1) T).
struct MeasurementSlot {
  Eigen::Index tick = 0;
  double offset_s = 0.0;  // t - k T (0 at a tick)
  bool at_tick = false;
};
// Throws InvalidArgument for a non-positive period or times that are not finite, increasing and
// inside [0, ticks T).
std::vector<MeasurementSlot> measurement_slots(const Eigen::VectorXd& times, double period_s,
                                               Eigen::Index ticks);

class ProportionalLoop {
 public:
  // The measurement instants and the record's length, fixed across evaluations.
  ProportionalLoop(const Eigen::VectorXd& times, double period_s, Eigen::Index ticks);

  // The plant's output at every instant in the loop u(k) = kp (r(k) - held(k)) from rest (x = 0,
  // held = 0): `plant` continuous SISO (strictly proper or not), r one entry per tick. Writes
  // `y` (resized to the number of instants). Throws InvalidArgument for a wrong plant or r.
  void simulate(const lti::StateSpace& plant, double kp, const Eigen::VectorXd& r,
                Eigen::VectorXd& y);

  Eigen::Index ticks() const { return ticks_; }
  const std::vector<MeasurementSlot>& slots() const { return slots_; }

 private:
  double period_;
  Eigen::Index ticks_;
  std::vector<MeasurementSlot> slots_;
  std::vector<int> offset_index_;  // per slot inside a period: which distinct offset
  std::vector<double> offsets_;    // the distinct offsets inside a period (s)
  // Work space, reused: x, the period's ZOH (A, B) and per offset C e^{A tau} and C Gamma(tau).
  std::vector<double> x_, xn_, ad_, bd_, c_phi_, c_gamma_;
};

}  // namespace vvt::loop
