#include "vvt/ident/synthetic_experiment.hpp"

#include <cmath>
#include <map>

#include "vvt/error.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::ident {

namespace {

// Exact ZOH propagation over dt, cached per distinct step (off-grid instants repeat a few steps).
class Propagator {
 public:
  explicit Propagator(const lti::StateSpace& plant) : plant_(plant) {}
  void step(Eigen::VectorXd& x, double u, double dt) {
    if (dt <= 0.0) return;
    const long long key = std::llround(dt * 1e12);
    auto it = cache_.find(key);
    if (it == cache_.end()) it = cache_.emplace(key, lti::c2d(plant_, dt)).first;
    x = it->second.a * x + it->second.b * u;
  }

 private:
  const lti::StateSpace& plant_;
  std::map<long long, lti::StateSpace> cache_;
};

}  // namespace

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
  const double d = plant.d(0, 0);
  auto output = [&](const Eigen::VectorXd& state, double u) {
    return (plant.c * state)(0, 0) + d * (u - u0);
  };

  PortableRandom rng(o.seed);
  auto measure = [&](double y_true) {
    double y = y_true + (o.noise_std_deg > 0.0 ? o.noise_std_deg * rng.normal() : 0.0);
    if (o.quantization_deg > 0.0) y = o.quantization_deg * std::round(y / o.quantization_deg);
    return y;
  };

  SyntheticExperiment out;
  MultirateRecord& rec = out.record;
  rec.input_period_s = T;
  rec.r.resize(ticks);
  rec.u.resize(ticks);
  const double t_end = static_cast<double>(ticks) * T;
  const auto count =
      static_cast<Eigen::Index>(std::floor((t_end - o.output_phase_s) / Ty - 1e-9)) + 1;
  rec.y_time.resize(std::max<Eigen::Index>(count, 0));
  rec.y.resize(rec.y_time.size());
  out.y_true.resize(rec.y_time.size());
  for (Eigen::Index j = 0; j < rec.y_time.size(); ++j) {
    // Snap to the tick grid when within rounding of a tick, so on-grid experiments stay on it.
    double t = o.output_phase_s + static_cast<double>(j) * Ty;
    const double k = std::round(t / T);
    if (std::abs(t - k * T) < 1e-9 * T) t = k * T;
    rec.y_time(j) = t;
  }

  Propagator propagate(plant);
  double u_prev = u_ff;
  double y_held = output(x, u_ff);
  Eigen::Index next = 0;
  for (Eigen::Index k = 0; k < ticks; ++k) {
    const double t_k = static_cast<double>(k) * T;
    // A measurement exactly at the tick sees the state before the new command.
    while (next < rec.y_time.size() && rec.y_time(next) <= t_k) {
      out.y_true(next) = output(x, u_prev);
      rec.y(next) = measure(out.y_true(next));
      y_held = rec.y(next);
      ++next;
    }
    rec.r(k) = o.reference_nominal_deg + (k >= lead ? prbs(k - lead) : 0.0);
    const double u = u_ff + o.kp * (rec.r(k) - y_held);
    rec.u(k) = u;
    double t = t_k;
    const double t_next = t_k + T;
    while (next < rec.y_time.size() && rec.y_time(next) < t_next) {
      propagate.step(x, u - u0, rec.y_time(next) - t);
      t = rec.y_time(next);
      out.y_true(next) = output(x, u);
      rec.y(next) = measure(out.y_true(next));
      // Used from the next tick on (it arrives between ticks).
      y_held = rec.y(next);
      ++next;
    }
    propagate.step(x, u - u0, t_next - t);
    u_prev = u;
  }
  return out;
}

SyntheticExperiment simulate_prbs_experiment(const lti::TransferFunction& plant,
                                             const SyntheticExperimentOptions& options) {
  return simulate_prbs_experiment(lti::to_state_space(plant), options);
}

}  // namespace vvt::ident
