#include "vvt/ident/synthetic_experiment.hpp"

#include <cmath>
#include <vector>

#include "vvt/error.hpp"
#include "vvt/loop/linear_plant.hpp"
#include "vvt/loop/loop_simulation.hpp"
#include "vvt/lti/analysis.hpp"

namespace vvt::ident {

SyntheticExperiment simulate_prbs_experiment(const lti::StateSpace& plant,
                                             const SyntheticExperimentOptions& o) {
  lti::validate(plant);
  if (plant.is_discrete() || !plant.is_siso()) {
    throw InvalidArgument("synthetic experiment: the plant must be continuous and SISO");
  }
  const double T = o.input_period_s;
  if (!(T > 0.0)) throw InvalidArgument("synthetic experiment: input period must be positive");
  const double Ty = o.output_period_s > 0.0 ? o.output_period_s : o.output_every_ticks * T;
  if (!(Ty >= T * (1.0 - 1e-12))) {
    throw InvalidArgument("synthetic experiment: the output period must be at least one tick");
  }
  if (o.output_phase_s < 0.0 || o.quantization_deg < 0.0 || o.noise_std_deg < 0.0) {
    throw InvalidArgument("synthetic experiment: negative phase, quantisation or noise");
  }
  const Eigen::VectorXd prbs = inverse_prbs(o.prbs);
  const auto lead = static_cast<Eigen::Index>(std::llround(o.lead_in_s / T));
  const Eigen::Index ticks = lead + prbs.size();

  const double dc = lti::dc_gain(plant)(0, 0);
  const double u0 = o.input_offset_v;
  const double u_ff = (o.feedforward ? o.reference_nominal_deg / dc : 0.0) + u0;
  // Start in the steady state of the constant input u_ff (and held measurement = its output).
  Eigen::VectorXd x = Eigen::VectorXd::Zero(plant.order());
  if (plant.order() > 0) {
    x = -plant.a.fullPivLu().solve(plant.b * (u_ff - u0));
  }
  SyntheticExperiment out;
  MultirateRecord& rec = out.record;
  rec.input_period_s = T;
  const double t_end = static_cast<double>(ticks) * T;
  const auto count =
      static_cast<Eigen::Index>(std::floor((t_end - o.output_phase_s) / Ty - 1e-9)) + 1;
  std::vector<double> times;
  for (Eigen::Index j = 0; j < std::max<Eigen::Index>(count, 0); ++j) {
    // Snap to the tick grid when within rounding of a tick, so on-grid experiments stay on it.
    double t = o.output_phase_s + static_cast<double>(j) * Ty;
    const double k = std::round(t / T);
    if (std::abs(t - k * T) < 1e-9 * T) t = k * T;
    times.push_back(t);
  }

  Eigen::VectorXd reference(ticks);
  for (Eigen::Index k = 0; k < ticks; ++k)
    reference(k) = o.reference_nominal_deg + (k >= lead ? prbs(k - lead) : 0.0);
  const loop::Sensor sensor{o.quantization_deg, 0.0, o.noise_std_deg, o.seed};
  loop::LinearPlant bench(plant, T, times, sensor, u0, x, u_ff);
  loop::ProportionalLaw law(o.kp, u_ff);
  loop::RunOptions run;
  run.period_s = T;
  run.initial_held = bench.output();  // the loop starts in steady state, its output held
  const loop::Trace trace = loop::run(bench, law, reference, run);

  rec.r = trace.r;
  rec.u = trace.u;
  const auto events = static_cast<Eigen::Index>(trace.measurements.size());
  if (events != static_cast<Eigen::Index>(times.size()))
    throw NumericalError("synthetic experiment: a measurement instant fell outside the record");
  rec.y_time.resize(events);
  rec.y.resize(events);
  out.y_true.resize(events);
  for (Eigen::Index j = 0; j < events; ++j) {
    const loop::Measurement& m = trace.measurements[static_cast<std::size_t>(j)];
    rec.y_time(j) = m.t;
    rec.y(j) = m.measured;
    out.y_true(j) = m.truth;
  }
  return out;
}

SyntheticExperiment simulate_prbs_experiment(const lti::TransferFunction& plant,
                                             const SyntheticExperimentOptions& options) {
  return simulate_prbs_experiment(lti::to_state_space(plant), options);
}

}  // namespace vvt::ident
