#include "vvt/loop/loop_simulation.hpp"

#include <cmath>

#include "vvt/error.hpp"

namespace vvt::loop {

Trace run(Plant& plant, Law& law, const Eigen::VectorXd& reference, const RunOptions& o) {
  if (!(std::isfinite(o.period_s) && o.period_s > 0.0))
    throw InvalidArgument("loop simulation: the period must be > 0 s");
  if (o.settle_ticks < 0) throw InvalidArgument("loop simulation: negative settle");
  const Eigen::Index n = reference.size();
  Trace trace;
  trace.r.resize(n);
  trace.u.resize(n);
  trace.y.resize(n);
  trace.held.resize(n);

  double held = o.initial_held;
  long age = 0;
  bool recording = false;
  double record_start = 0.0;
  const double record_end = static_cast<double>(n) * o.period_s;
  std::vector<Measurement> arrived;
  auto take = [&] {
    for (const Measurement& m : arrived) {
      held = m.measured;
      age = 0;
      if (!recording) continue;
      const double t = m.t - record_start;
      // Strictly inside the record and strictly increasing (a plant's event clock can repeat).
      if (t >= 0.0 && t < record_end &&
          (trace.measurements.empty() || t > trace.measurements.back().t)) {
        trace.measurements.push_back({t, m.measured, m.truth});
      }
    }
    arrived.clear();
  };
  auto tick = [&](double r, Eigen::Index k) {
    plant.measure_at_tick(arrived);
    take();
    if (k >= 0) {
      trace.r(k) = r;
      trace.y(k) = plant.output();
      trace.held(k) = held;
    }
    const double u = law.command(r, held, age);
    if (k >= 0) trace.u(k) = u;
    plant.advance(u, arrived);
    ++age;
    take();
  };

  for (long k = 0; k < o.settle_ticks; ++k) tick(o.settle_reference, -1);
  if (o.on_record_start) o.on_record_start();
  recording = true;
  record_start = plant.time();
  for (Eigen::Index k = 0; k < n; ++k) tick(reference(k), k);
  return trace;
}

}  // namespace vvt::loop
