#include "vvt/loop/proportional_loop.hpp"

#include <cmath>
#include <map>
#include <string>

#include "vvt/error.hpp"
#include "vvt/lti/discretize.hpp"

namespace vvt::loop {

std::vector<MeasurementSlot> measurement_slots(const Eigen::VectorXd& times, double period_s,
                                               Eigen::Index ticks) {
  if (!(std::isfinite(period_s) && period_s > 0.0))
    throw InvalidArgument("measurement slots: the period must be > 0 s");
  std::vector<MeasurementSlot> out;
  out.reserve(static_cast<std::size_t>(times.size()));
  const double end = static_cast<double>(ticks) * period_s;
  for (Eigen::Index j = 0; j < times.size(); ++j) {
    const double t = times(j);
    if (!std::isfinite(t) || t < 0.0 || !(t < end) || (j > 0 && !(t > times(j - 1))))
      throw InvalidArgument(
          "measurement slots: times must be finite, increasing and in the record");
    // The tick k with k T <= t < (k + 1) T, in the engine's arithmetic (tick * period).
    auto k = static_cast<Eigen::Index>(std::floor(t / period_s));
    while (k > 0 && static_cast<double>(k) * period_s > t) --k;
    while (static_cast<double>(k + 1) * period_s <= t) ++k;
    const double tk = static_cast<double>(k) * period_s;
    out.push_back({k, t - tk, t == tk});
  }
  return out;
}

ProportionalLoop::ProportionalLoop(const Eigen::VectorXd& times, double period_s,
                                   Eigen::Index ticks)
    : period_(period_s), ticks_(ticks), slots_(measurement_slots(times, period_s, ticks)) {
  // Offsets keyed to the picosecond, as LinearPlant caches its partial-period steps.
  std::map<long long, int> index;
  offset_index_.assign(slots_.size(), -1);
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    if (slots_[i].at_tick) continue;
    const long long key = std::llround(slots_[i].offset_s * 1e12);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, static_cast<int>(offsets_.size())).first;
      offsets_.push_back(slots_[i].offset_s);
    }
    offset_index_[i] = it->second;
  }
}

void ProportionalLoop::simulate(const lti::StateSpace& plant, double kp, const Eigen::VectorXd& r,
                                Eigen::VectorXd& y) {
  lti::validate(plant);
  if (plant.is_discrete() || !plant.is_siso())
    throw InvalidArgument("proportional loop: the plant must be continuous and SISO");
  if (r.size() != ticks_)
    throw InvalidArgument("proportional loop: r has " + std::to_string(r.size()) +
                          " entries, the record " + std::to_string(ticks_) + " ticks");
  const auto n = static_cast<std::size_t>(plant.order());
  const double d = plant.d(0, 0);
  x_.assign(n, 0.0);
  xn_.assign(n, 0.0);
  ad_.resize(n * n);
  bd_.resize(n);
  {
    const lti::StateSpace z = lti::c2d(plant, period_);
    for (std::size_t i = 0; i < n; ++i) {
      bd_[i] = z.b(static_cast<Eigen::Index>(i), 0);
      for (std::size_t j = 0; j < n; ++j)
        ad_[i * n + j] = z.a(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
    }
  }
  c_phi_.resize(offsets_.size() * n);
  c_gamma_.resize(offsets_.size());
  for (std::size_t o = 0; o < offsets_.size(); ++o) {
    const lti::StateSpace z = lti::c2d(plant, offsets_[o]);
    const Eigen::RowVectorXd cp = plant.c * z.a;
    for (std::size_t i = 0; i < n; ++i) c_phi_[o * n + i] = cp(static_cast<Eigen::Index>(i));
    c_gamma_[o] = (plant.c * z.b)(0, 0) + d;
  }
  const Eigen::RowVectorXd c = plant.c;
  y.resize(static_cast<Eigen::Index>(slots_.size()));
  double held = 0.0, u_prev = 0.0;
  std::size_t m = 0;
  for (Eigen::Index k = 0; k < ticks_; ++k) {
    while (m < slots_.size() && slots_[m].tick == k && slots_[m].at_tick) {
      double v = d * u_prev;
      for (std::size_t i = 0; i < n; ++i) v += c(static_cast<Eigen::Index>(i)) * x_[i];
      y(static_cast<Eigen::Index>(m)) = v;
      held = v;
      ++m;
    }
    const double u = kp * (r(k) - held);
    while (m < slots_.size() && slots_[m].tick == k) {
      const auto o = static_cast<std::size_t>(offset_index_[m]);
      double v = c_gamma_[o] * u;
      for (std::size_t i = 0; i < n; ++i) v += c_phi_[o * n + i] * x_[i];
      y(static_cast<Eigen::Index>(m)) = v;
      held = v;  // arrives inside the period: the law uses it from the next tick on
      ++m;
    }
    for (std::size_t i = 0; i < n; ++i) {
      double v = bd_[i] * u;
      for (std::size_t j = 0; j < n; ++j) v += ad_[i * n + j] * x_[j];
      xn_[i] = v;
    }
    x_.swap(xn_);
    u_prev = u;
  }
}

}  // namespace vvt::loop
