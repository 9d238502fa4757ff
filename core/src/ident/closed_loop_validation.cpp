#include "vvt/ident/closed_loop_validation.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "vvt/error.hpp"
#include "vvt/loop/linear_plant.hpp"
#include "vvt/loop/loop_simulation.hpp"

namespace vvt::ident {

ClosedLoopValidation validate_closed_loop(const lti::StateSpace& plant,
                                          const MultirateRecord& record, double kp, double settle_s,
                                          std::optional<double> reference_at_rest) {
  validate(record);
  lti::validate(plant);
  if (!plant.is_siso()) throw InvalidArgument("closed-loop validation: the plant must be SISO");
  if (!std::isfinite(kp)) throw InvalidArgument("closed-loop validation: kp must be finite");
  if (!(settle_s >= 0.0) || !std::isfinite(settle_s))
    throw InvalidArgument("closed-loop validation: settle must be >= 0 s");
  const double ts = record.input_period_s;
  const Eigen::Index n = record.r.size();
  if (n == 0) throw DataError("closed-loop validation: the record has no ticks");

  const std::vector<double> times(record.y_time.data(),
                                  record.y_time.data() + record.y_time.size());
  loop::LinearPlant model(plant, ts, times, loop::Sensor{}, 0.0,
                          Eigen::VectorXd::Zero(plant.order()), 0.0);
  loop::ProportionalLaw law(kp, 0.0);
  loop::RunOptions run;
  run.period_s = ts;
  if (reference_at_rest && !std::isfinite(*reference_at_rest))
    throw InvalidArgument("closed-loop validation: the reference at rest must be finite");
  const Eigen::VectorXd reference = record.r.array() - reference_at_rest.value_or(record.r(0));
  const loop::Trace trace = loop::run(model, law, reference, run);
  if (trace.measurements.size() != times.size())
    throw DataError("closed-loop validation: a measurement instant lies outside the record");

  ClosedLoopValidation out;
  const Eigen::Index m = record.y_time.size();
  out.y_time = record.y_time;
  out.y_measured = record.y;
  out.y_model.resize(m);
  out.r.resize(m);
  std::vector<Eigen::Index> after;
  for (Eigen::Index j = 0; j < m; ++j) {
    out.y_model(j) = trace.measurements[static_cast<std::size_t>(j)].truth;
    const auto tick = std::min<Eigen::Index>(
        n - 1, static_cast<Eigen::Index>(std::floor(record.y_time(j) / ts + 1e-9)));
    out.r(j) = record.r(tick);
    if (record.y_time(j) >= settle_s) after.push_back(j);
  }
  if (after.size() < 2) {
    throw DataError("closed-loop validation: fewer than 2 measurements after the settle of " +
                    std::to_string(settle_s) + " s");
  }
  double offset = 0.0;
  for (Eigen::Index j : after) offset += out.y_measured(j) - out.y_model(j);
  offset /= static_cast<double>(after.size());
  out.output_offset = offset;
  out.y_model.array() += offset;
  double mean = 0.0;
  for (Eigen::Index j : after) mean += out.y_measured(j);
  mean /= static_cast<double>(after.size());
  double err = 0.0, spread = 0.0;
  for (Eigen::Index j : after) {
    err += std::pow(out.y_measured(j) - out.y_model(j), 2);
    spread += std::pow(out.y_measured(j) - mean, 2);
  }
  if (!(spread > 0.0))
    throw DataError("closed-loop validation: the measured output is constant after the settle");
  out.compared = static_cast<int>(after.size());
  out.nrmse = std::sqrt(err / spread);
  return out;
}

}  // namespace vvt::ident
