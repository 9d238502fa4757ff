#include "vvt/loop/linear_plant.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "vvt/error.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::loop {

LinearPlant::LinearPlant(const lti::StateSpace& plant, double period_s,
                         std::vector<double> measurement_times, const Sensor& sensor, double u0,
                         const Eigen::VectorXd& x0, double initial_command)
    : plant_(plant),
      period_(period_s),
      times_(std::move(measurement_times)),
      sensor_(sensor),
      rng_(sensor.seed),
      u0_(u0),
      x_(x0),
      applied_(initial_command) {
  lti::validate(plant_);
  if (!plant_.is_siso()) throw InvalidArgument("linear plant: the plant must be SISO");
  if (!(std::isfinite(period_) && period_ > 0.0))
    throw InvalidArgument("linear plant: the period must be > 0 s");
  if (x_.size() != plant_.order())
    throw InvalidArgument("linear plant: the initial state has " + std::to_string(x_.size()) +
                          " entries, the plant " + std::to_string(plant_.order()) + " states");
  if (!(sensor_.quantization >= 0.0) || !(sensor_.noise_std >= 0.0) ||
      !std::isfinite(sensor_.offset))
    throw InvalidArgument("linear plant: negative quantisation or noise, or a non-finite offset");
  for (std::size_t i = 0; i < times_.size(); ++i) {
    if (!std::isfinite(times_[i]) || (i > 0 && !(times_[i] > times_[i - 1])))
      throw InvalidArgument("linear plant: measurement times must be finite and increasing");
  }
  if (plant_.is_discrete()) {
    if (std::abs(plant_.ts - period_) > 1e-12 * period_) {
      throw InvalidArgument("linear plant: a discrete plant must have the control period " +
                            std::to_string(period_) + " s, got " + std::to_string(plant_.ts) +
                            " s");
    }
    for (double t : times_) {
      if (std::abs(t / period_ - std::round(t / period_)) > 1e-9)
        throw InvalidArgument("linear plant: a discrete plant is measured only at ticks");
    }
  }
}

void LinearPlant::propagate(double input, double dt) {
  if (dt <= 0.0) return;
  const long long key = std::llround(dt * 1e12);
  auto it = zoh_.find(key);
  if (it == zoh_.end()) it = zoh_.emplace(key, lti::c2d(plant_, dt)).first;
  x_ = it->second.a * x_ + it->second.b * input;
}

Measurement LinearPlant::measure(double t, double truth) {
  double y = truth + (sensor_.noise_std > 0.0 ? sensor_.noise_std * rng_.normal() : 0.0);
  // Quantisation is of the absolute output; without an offset y itself is that.
  if (sensor_.offset != 0.0) y += sensor_.offset;
  if (sensor_.quantization > 0.0) y = sensor_.quantization * std::round(y / sensor_.quantization);
  if (sensor_.offset != 0.0) y -= sensor_.offset;
  return {t, y, truth};
}

void LinearPlant::measure_at_tick(std::vector<Measurement>& out) {
  const double t_k = time();
  while (next_ < times_.size() && times_[next_] <= t_k) {
    out.push_back(measure(times_[next_], output_with(applied_)));
    ++next_;
  }
}

void LinearPlant::advance(double command, std::vector<Measurement>& out) {
  const double input = command - u0_;
  const double t_k = time();
  const double t_next = t_k + period_;
  double t = t_k;
  if (!plant_.is_discrete()) {
    while (next_ < times_.size() && times_[next_] < t_next) {
      propagate(input, times_[next_] - t);
      t = times_[next_];
      out.push_back(measure(t, output_with(command)));
      ++next_;
    }
    propagate(input, t_next - t);
  } else {
    x_ = plant_.a * x_ + plant_.b * input;
  }
  applied_ = command;
  ++tick_;
}

}  // namespace vvt::loop
