#pragma once
// Parameters of the simulated hydraulic vane cam phaser (phaser_model.hpp) and its operating point.
// The defaults reproduce the bench of Ren & Zhu (2011); tests/unit/sim checks them against the
// paper (open-loop step settling, almost binary open-loop steady states, engine-cycle oscillation,
// identified models, PI step table).
//
// Units: phase in crank degrees, advance positive (0 = full-retard stop). Torques in N m, positive
// when they push the vane towards retard. Solenoid force and spool position in duty-equivalent %.

#include <array>

namespace vvt::sim {

// Conditions the bench imposes; may change while the model runs.
struct OperatingPoint {
  double rpm = 1500.0;       // engine (crank) speed, 600 ... 3000 rpm
  double oil_psi = 60.0;     // oil supply pressure, 30 ... 80 psi
  double oil_temp_c = 90.0;  // oil temperature, -20 ... 150 degC (sets the leakage)
};

struct PhaserParameters {
  // --- simulation --------------------------------------------------------------------------------
  double internal_step_s = 0.00025;  // fine integration step (s), at most 0.5 ms

  // --- solenoid driver and spool valve -----------------------------------------------------------
  double input_min_v = 0.0;                 // command giving the minimum duty (V)
  double input_max_v = 5.0;                 // command giving the maximum duty (V)
  double duty_min_percent = 1.0;            // PWM duty at input_min_v (%)
  double duty_max_percent = 99.0;           // PWM duty at input_max_v (%), linear in between
  double solenoid_time_constant_s = 0.004;  // coil current lag behind the duty (s)
  double spool_time_constant_s = 0.08;      // spool position lag behind the solenoid force (s)
  double spool_null_duty_percent = 50.0;    // spool centred, both chamber ports covered (%)
  double spool_dead_band_percent = 0.3;     // half-width of the land overlap around the null (%)
  double spool_hysteresis_percent = 1.0;    // full width of the spool friction play (%)
  // Spool travel beyond the dead band at which a port is fully open (%).
  double spool_full_open_percent = 13.0;
  // Metering-edge shape: port area ~ (travel beyond the dead band / full open)^exponent.
  double port_opening_exponent = 1.3;

  // --- hydraulics --------------------------------------------------------------------------------
  // Phase rate with a fully open port, no load and the reference oil pressure (deg/s). Advancing
  // fills the advance chamber from the supply against the cam load; retarding is helped by the
  // load but limited by the trapped oil bleeding back to the sump through a restricted drain.
  double advance_rate_deg_s = 110.0;
  double retard_rate_deg_s = 52.0;
  double reference_oil_psi = 60.0;  // pressure at which the rates above hold (psi)
  // Leakage past the vane seals and spool lands: phase rate per psi of load pressure (deg/s/psi)
  // at the reference temperature, scaled by exp(coefficient (T - T_ref)) as the oil thins.
  double leakage_deg_s_per_psi = 1.7;
  double leakage_reference_temp_c = 90.0;        // (degC)
  double leakage_temp_coefficient_per_c = 0.01;  // (1/degC)
  double vane_torque_per_psi_nm = 0.25;  // vane torque per psi of chamber pressure difference
  double vane_time_constant_s = 0.012;   // vane rate lag behind the oil flow (inertia, oil
                                         // compressibility) (s)

  // --- cam shaft load ----------------------------------------------------------------------------
  double cam_friction_torque_nm = 2.5;      // mean cam-shaft friction torque (retarding)
  double spring_torque_at_retard_nm = 5.3;  // bias spring torque at 0 deg (advancing)
  double spring_rate_nm_per_deg = 0.2;      // the spring unwinds this much per advanced degree
  // Valve-event ripple: harmonics 1..4 of the engine-cycle frequency rpm/120 Hz (one cam
  // revolution), amplitude (N m) and phase (rad) in cam angle.
  std::array<double, 4> ripple_torque_nm = {3.0, 1.0, 0.5, 0.25};
  std::array<double, 4> ripple_phase_rad = {0.785, 0.3, 1.2, 0.0};
  // Torsional wind-up of timing belt, cam shaft and oil column under the ripple torque: measured
  // phase deflection per N m (deg/N m).
  double torsional_compliance_deg_per_nm = 0.25;

  // --- travel and sensing ------------------------------------------------------------------------
  double travel_deg = 30.0;                  // end stops at 0 and travel_deg
  int cam_events_per_cycle = 4;              // cam-phase measurements per engine cycle (720 deg)
  double cam_event_offset_crank_deg = 20.0;  // crank angle of the first cam event at zero phase
  double sensor_resolution_deg = 1.0;        // quantisation of the measured phase
  double sensor_noise_deg = 0.15;            // standard deviation of the edge timing jitter (deg)
};

// Throw vvt::InvalidArgument naming the first field that is out of its domain.
void validate(const PhaserParameters& params);
void validate(const OperatingPoint& op);

}  // namespace vvt::sim
