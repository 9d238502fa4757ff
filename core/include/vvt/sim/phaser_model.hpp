#pragma once
// Deterministic nonlinear model of a hydraulic vane cam phaser on a cam shaft driven at engine
// speed (design.md §7). Integrated at a fixed fine step; the control loop holds the command over a
// 5 ms tick and reads the cam-phase measurements that arrive at the cam events (4 per engine cycle,
// not on the tick grid in general).
//
//   command (V) -> PWM duty -> solenoid lag -> spool friction play -> spool lag -> port opening
//   (dead band, saturation) -> oil flow against/with the cam load (orifice law, oil pressure) plus
//   leakage (oil temperature) -> vane rate lag -> phase with end stops; measured phase = phase +
//   torsional wind-up under the cam-torque ripple, sampled at the cam events, 1 deg resolution.
//
// Same parameters, operating point, seed and inputs -> the same outputs, bit for bit.

#include <cstdint>
#include <optional>

#include "vvt/portable_random.hpp"
#include "vvt/sim/phaser_parameters.hpp"

namespace vvt::sim {

struct CamMeasurement {
  double time_s = 0.0;     // time of the cam event (s since the model started)
  double phase_deg = 0.0;  // measured cam phase (crank deg), quantised to the sensor resolution
};

class PhaserModel {
 public:
  // Throws InvalidArgument for parameters/operating point out of range or an initial phase outside
  // the travel.
  explicit PhaserModel(const PhaserParameters& params = {}, const OperatingPoint& op = {},
                       std::uint64_t seed = 1, double initial_phase_deg = 0.0);

  // Takes effect from the next step.
  void set_operating_point(const OperatingPoint& op);
  const OperatingPoint& operating_point() const { return op_; }
  const PhaserParameters& parameters() const { return params_; }

  // Sets the command held from now on; clamped to [input_min_v, input_max_v]. Throws
  // InvalidArgument for a non-finite value (the control loop guards against those).
  void set_command(double volts);
  double command() const { return command_v_; }

  // One fine step; returns the cam measurement if a cam event happened during it.
  std::optional<CamMeasurement> step();

  // Steps for duration_s (rounded to whole fine steps), calling on_measurement(const
  // CamMeasurement&) for every cam event.
  template <class OnMeasurement>
  void advance(double duration_s, OnMeasurement&& on_measurement) {
    const long steps = steps_for(duration_s);
    for (long i = 0; i < steps; ++i) {
      if (auto m = step()) on_measurement(*m);
    }
  }
  // Number of fine steps in duration_s; InvalidArgument if negative or not finite.
  long steps_for(double duration_s) const;

  double time_s() const { return static_cast<double>(step_count_) * params_.internal_step_s; }
  double phase_deg() const { return phase_deg_; }                 // vane phase, no wind-up
  double measured_phase_deg() const { return total_phase_deg_; }  // with wind-up, unquantised
  double spool_percent() const { return spool_; }                 // duty-equivalent position
  double duty_percent() const;                                    // of the current command
  // Engine-cycle (cam revolution) frequency rpm/120 Hz.
  double engine_cycle_hz() const { return op_.rpm / 120.0; }

 private:
  double ripple_torque_nm(double cam_angle_rad) const;
  double noise_sample();

  PhaserParameters params_;
  OperatingPoint op_;
  // precomputed per step
  double sol_alpha_ = 0.0, spool_alpha_ = 0.0, vane_alpha_ = 0.0, leak_scale_ = 1.0;
  double supply_psi_ = 0.0;
  // state
  double command_v_ = 0.0;
  double solenoid_ = 0.0;    // solenoid force (duty-equivalent %)
  double played_ = 0.0;      // force after the friction play (%)
  double spool_ = 0.0;       // spool position (%)
  double rate_deg_s_ = 0.0;  // vane rate
  double phase_deg_ = 0.0;
  double total_phase_deg_ = 0.0;
  double crank_deg_ = 0.0;       // crank angle since start, unwrapped
  double next_event_deg_ = 0.0;  // sensor angle of the next cam event
  std::uint64_t step_count_ = 0;
  PortableRandom rng_;  // sensor noise
};

}  // namespace vvt::sim
