#include "vvt/sim/phaser_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "vvt/error.hpp"

namespace vvt::sim {

namespace {

constexpr double kCycleCrankDeg = 720.0;  // one engine cycle = one cam revolution

void require_parameter(bool ok, const std::string& what) {
  if (!ok) throw InvalidArgument("phaser parameters: " + what);
}

bool finite_positive(double x) {
  return std::isfinite(x) && x > 0.0;
}
bool finite_non_negative(double x) {
  return std::isfinite(x) && x >= 0.0;
}

}  // namespace

void validate(const PhaserParameters& p) {
  require_parameter(finite_positive(p.internal_step_s) && p.internal_step_s <= 0.0005,
                    "internal_step_s must be in (0, 0.0005] s");
  require_parameter(
      std::isfinite(p.input_min_v) && std::isfinite(p.input_max_v) && p.input_max_v > p.input_min_v,
      "input_max_v must exceed input_min_v");
  require_parameter(std::isfinite(p.duty_min_percent) && std::isfinite(p.duty_max_percent) &&
                        p.duty_min_percent >= 0.0 && p.duty_max_percent <= 100.0 &&
                        p.duty_max_percent > p.duty_min_percent,
                    "duty range must satisfy 0 <= duty_min_percent < duty_max_percent <= 100");
  require_parameter(finite_positive(p.solenoid_time_constant_s),
                    "solenoid_time_constant_s must be > 0");
  require_parameter(finite_positive(p.spool_time_constant_s), "spool_time_constant_s must be > 0");
  require_parameter(std::isfinite(p.spool_null_duty_percent),
                    "spool_null_duty_percent must be finite");
  require_parameter(finite_non_negative(p.spool_dead_band_percent),
                    "spool_dead_band_percent must be >= 0");
  require_parameter(finite_non_negative(p.spool_hysteresis_percent),
                    "spool_hysteresis_percent must be >= 0");
  require_parameter(finite_positive(p.spool_full_open_percent),
                    "spool_full_open_percent must be > 0");
  require_parameter(std::isfinite(p.port_opening_exponent) && p.port_opening_exponent >= 0.5 &&
                        p.port_opening_exponent <= 3.0,
                    "port_opening_exponent must be in 0.5 ... 3");
  require_parameter(finite_positive(p.advance_rate_deg_s), "advance_rate_deg_s must be > 0");
  require_parameter(finite_positive(p.retard_rate_deg_s), "retard_rate_deg_s must be > 0");
  require_parameter(finite_positive(p.reference_oil_psi), "reference_oil_psi must be > 0");
  require_parameter(finite_non_negative(p.leakage_deg_s_per_psi),
                    "leakage_deg_s_per_psi must be >= 0");
  require_parameter(std::isfinite(p.leakage_reference_temp_c),
                    "leakage_reference_temp_c must be finite");
  require_parameter(std::isfinite(p.leakage_temp_coefficient_per_c),
                    "leakage_temp_coefficient_per_c must be finite");
  require_parameter(finite_positive(p.vane_torque_per_psi_nm),
                    "vane_torque_per_psi_nm must be > 0");
  require_parameter(finite_positive(p.vane_time_constant_s), "vane_time_constant_s must be > 0");
  require_parameter(std::isfinite(p.cam_friction_torque_nm),
                    "cam_friction_torque_nm must be finite");
  require_parameter(std::isfinite(p.spring_torque_at_retard_nm),
                    "spring_torque_at_retard_nm must be finite");
  require_parameter(std::isfinite(p.spring_rate_nm_per_deg),
                    "spring_rate_nm_per_deg must be finite");
  for (std::size_t h = 0; h < p.ripple_torque_nm.size(); ++h) {
    require_parameter(
        finite_non_negative(p.ripple_torque_nm[h]) && std::isfinite(p.ripple_phase_rad[h]),
        "ripple harmonic " + std::to_string(h + 1) + " must be finite, amplitude >= 0");
  }
  require_parameter(finite_non_negative(p.torsional_compliance_deg_per_nm),
                    "torsional_compliance_deg_per_nm must be >= 0");
  require_parameter(finite_positive(p.travel_deg), "travel_deg must be > 0");
  require_parameter(p.cam_events_per_cycle >= 1 && p.cam_events_per_cycle <= 64,
                    "cam_events_per_cycle must be in 1 ... 64");
  require_parameter(std::isfinite(p.cam_event_offset_crank_deg),
                    "cam_event_offset_crank_deg must be finite");
  require_parameter(finite_positive(p.sensor_resolution_deg), "sensor_resolution_deg must be > 0");
  require_parameter(finite_non_negative(p.sensor_noise_deg), "sensor_noise_deg must be >= 0");
}

void validate(const OperatingPoint& op) {
  if (!(std::isfinite(op.rpm) && op.rpm >= 600.0 && op.rpm <= 3000.0)) {
    throw InvalidArgument("operating point: rpm must be in 600 ... 3000 (got " +
                          std::to_string(op.rpm) + ")");
  }
  if (!(std::isfinite(op.oil_psi) && op.oil_psi >= 30.0 && op.oil_psi <= 80.0)) {
    throw InvalidArgument("operating point: oil_psi must be in 30 ... 80 (got " +
                          std::to_string(op.oil_psi) + ")");
  }
  if (!(std::isfinite(op.oil_temp_c) && op.oil_temp_c >= -20.0 && op.oil_temp_c <= 150.0)) {
    throw InvalidArgument("operating point: oil_temp_c must be in -20 ... 150 (got " +
                          std::to_string(op.oil_temp_c) + ")");
  }
}

PhaserModel::PhaserModel(const PhaserParameters& params, const OperatingPoint& op,
                         std::uint64_t seed, double initial_phase_deg)
    : params_(params), rng_(seed, PortableRandom::NormalGrid::half_open) {
  validate(params_);
  if (!(std::isfinite(initial_phase_deg) && initial_phase_deg >= 0.0 &&
        initial_phase_deg <= params_.travel_deg)) {
    throw InvalidArgument("initial phase must lie within the travel 0 ... " +
                          std::to_string(params_.travel_deg) + " deg");
  }
  const double dt = params_.internal_step_s;
  sol_alpha_ = -std::expm1(-dt / params_.solenoid_time_constant_s);
  spool_alpha_ = -std::expm1(-dt / params_.spool_time_constant_s);
  vane_alpha_ = -std::expm1(-dt / params_.vane_time_constant_s);
  set_operating_point(op);
  set_command(params_.input_min_v);
  // Start at rest: solenoid and spool settled for the minimum command.
  solenoid_ = played_ = spool_ = duty_percent();
  phase_deg_ = initial_phase_deg;
  total_phase_deg_ = phase_deg_ + params_.torsional_compliance_deg_per_nm * ripple_torque_nm(0.0);
  const double spacing = kCycleCrankDeg / params_.cam_events_per_cycle;
  // First event strictly ahead of the current sensor angle.
  const double sensor = total_phase_deg_;
  next_event_deg_ = params_.cam_event_offset_crank_deg;
  while (next_event_deg_ <= sensor) next_event_deg_ += spacing;
  while (next_event_deg_ - spacing > sensor) next_event_deg_ -= spacing;
}

void PhaserModel::set_operating_point(const OperatingPoint& op) {
  validate(op);
  op_ = op;
  supply_psi_ = op.oil_psi;
  leak_scale_ =
      params_.leakage_deg_s_per_psi * std::exp(params_.leakage_temp_coefficient_per_c *
                                               (op.oil_temp_c - params_.leakage_reference_temp_c));
}

void PhaserModel::set_command(double volts) {
  if (!std::isfinite(volts)) throw InvalidArgument("phaser command must be finite");
  command_v_ = std::clamp(volts, params_.input_min_v, params_.input_max_v);
}

double PhaserModel::duty_percent() const {
  const double fraction =
      (command_v_ - params_.input_min_v) / (params_.input_max_v - params_.input_min_v);
  return params_.duty_min_percent +
         (params_.duty_max_percent - params_.duty_min_percent) * fraction;
}

long PhaserModel::steps_for(double duration_s) const {
  if (!(std::isfinite(duration_s) && duration_s >= 0.0)) {
    throw InvalidArgument("duration must be a finite, non-negative number of seconds");
  }
  return std::lround(duration_s / params_.internal_step_s);
}

double PhaserModel::ripple_torque_nm(double cam_angle_rad) const {
  // Harmonic h of the cam revolution via complex powers of e^{i psi} (one sin/cos per call).
  const double c1 = std::cos(cam_angle_rad), s1 = std::sin(cam_angle_rad);
  double ch = 1.0, sh = 0.0, torque = 0.0;
  for (std::size_t h = 0; h < params_.ripple_torque_nm.size(); ++h) {
    const double c = ch * c1 - sh * s1;
    const double s = sh * c1 + ch * s1;
    ch = c;
    sh = s;
    // cos(h psi + phi) = cos(h psi) cos(phi) - sin(h psi) sin(phi)
    const double phi = params_.ripple_phase_rad[h];
    torque += params_.ripple_torque_nm[h] * (ch * std::cos(phi) - sh * std::sin(phi));
  }
  return torque;
}

double PhaserModel::noise_sample() {
  return rng_.normal();
}

std::optional<CamMeasurement> PhaserModel::step() {
  const PhaserParameters& p = params_;
  const double dt = p.internal_step_s;

  // Solenoid and spool: lag, friction play (hysteresis), lag.
  solenoid_ += (duty_percent() - solenoid_) * sol_alpha_;
  const double half_play = 0.5 * p.spool_hysteresis_percent;
  if (solenoid_ - played_ > half_play) played_ = solenoid_ - half_play;
  if (played_ - solenoid_ > half_play) played_ = solenoid_ + half_play;
  spool_ += (played_ - spool_) * spool_alpha_;

  // Port opening in [-1, 1]: zero inside the land overlap, saturating when fully open.
  const double offset = spool_ - p.spool_null_duty_percent;
  const double beyond = std::abs(offset) - p.spool_dead_band_percent;
  const double opening =
      beyond <= 0.0 ? 0.0
                    : std::copysign(std::pow(std::min(beyond / p.spool_full_open_percent, 1.0),
                                             p.port_opening_exponent),
                                    offset);

  // Cam load (positive = towards retard) as a chamber pressure difference.
  const double cam_angle_rad =
      2.0 * std::numbers::pi * (crank_deg_ + total_phase_deg_) / kCycleCrankDeg;
  const double ripple = ripple_torque_nm(cam_angle_rad);
  const double spring = p.spring_torque_at_retard_nm - p.spring_rate_nm_per_deg * phase_deg_;
  const double load_psi = (p.cam_friction_torque_nm + ripple - spring) / p.vane_torque_per_psi_nm;

  // Orifice law: advancing pushes oil against the load, retarding is helped by it but drains
  // through the restricted bleed path.
  double flow_rate = 0.0;
  if (opening > 0.0) {
    flow_rate = opening * p.advance_rate_deg_s *
                std::sqrt(std::max(supply_psi_ - load_psi, 0.0) / p.reference_oil_psi);
  } else if (opening < 0.0) {
    flow_rate = opening * p.retard_rate_deg_s *
                std::sqrt(std::max(supply_psi_ + load_psi, 0.0) / p.reference_oil_psi);
  }
  const double target_rate = flow_rate - leak_scale_ * load_psi;
  rate_deg_s_ += (target_rate - rate_deg_s_) * vane_alpha_;

  phase_deg_ += rate_deg_s_ * dt;
  if (phase_deg_ <= 0.0) {
    phase_deg_ = 0.0;
    rate_deg_s_ = std::max(rate_deg_s_, 0.0);
  } else if (phase_deg_ >= p.travel_deg) {
    phase_deg_ = p.travel_deg;
    rate_deg_s_ = std::min(rate_deg_s_, 0.0);
  }

  // Crank and the cam sensor: an event when the cam (crank angle + phase) passes the next tooth.
  const double previous_total = total_phase_deg_;
  const double previous_sensor = crank_deg_ + previous_total;
  crank_deg_ += 6.0 * op_.rpm * dt;
  total_phase_deg_ = phase_deg_ + p.torsional_compliance_deg_per_nm * ripple;
  const double sensor = crank_deg_ + total_phase_deg_;
  ++step_count_;

  std::optional<CamMeasurement> measurement;
  if (sensor >= next_event_deg_) {
    const double fraction =
        std::clamp((next_event_deg_ - previous_sensor) / (sensor - previous_sensor), 0.0, 1.0);
    const double phase_at_event = previous_total + fraction * (total_phase_deg_ - previous_total);
    const double noisy = phase_at_event + p.sensor_noise_deg * noise_sample();
    const double quantised =
        p.sensor_resolution_deg * std::floor(noisy / p.sensor_resolution_deg + 0.5);
    measurement = CamMeasurement{time_s() - (1.0 - fraction) * dt, quantised};
    next_event_deg_ += kCycleCrankDeg / p.cam_events_per_cycle;
  }
  // Keep the unwrapped angles small (exact: both shift by whole cycles).
  if (crank_deg_ > 100.0 * kCycleCrankDeg) {
    crank_deg_ -= 100.0 * kCycleCrankDeg;
    next_event_deg_ -= 100.0 * kCycleCrankDeg;
  }
  return measurement;
}

}  // namespace vvt::sim
