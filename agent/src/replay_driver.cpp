#include "replay_driver.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "vvt/api/experiment_csv.hpp"

namespace vvt::agent {

namespace {
// A measurement at most this many ticks before a row's start still belongs to that row (the
// text of the CSV rounds times; the writer allows 1e-9 of a period).
constexpr double kRowTolerance = 1e-6;

std::ifstream open(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("replay: cannot read '" + path + "'");
  return in;
}
}  // namespace

ReplayDriver::ReplayDriver(const std::string& path, const sim::OperatingPoint& fallback,
                           double period_s, bool loop)
    : ReplayDriver(open(path), path, fallback, period_s, loop) {}

ReplayDriver::ReplayDriver(std::istream&& csv, const std::string& name,
                           const sim::OperatingPoint& fallback, double period_s, bool loop)
    : name_(name), op_(fallback), period_s_(period_s), loop_(loop) {
  api::ExperimentCsv file;
  try {
    file = api::read_experiment_csv(csv);
  } catch (const api::CsvError& e) {
    throw std::runtime_error("replay: " + name + ": " + e.what());
  }
  const auto& rec = file.record;
  if (std::abs(rec.input_period_s - period_s) > 1e-9) {
    throw std::runtime_error("replay: " + name + " was recorded at a period of " +
                             std::to_string(rec.input_period_s) + " s; the loop runs at " +
                             std::to_string(period_s) + " s");
  }
  if (rec.y.size() == 0) throw std::runtime_error("replay: " + name + " holds no measurement");
  const auto& meta = file.metadata;
  op_.rpm = meta.rpm.value_or(op_.rpm);
  op_.oil_psi = meta.oil_psi.value_or(op_.oil_psi);
  op_.oil_temp_c = meta.oil_temp_c.value_or(op_.oil_temp_c);
  try {
    sim::validate(op_);
  } catch (const std::exception& e) {
    throw std::runtime_error("replay: " + name + ": operating point: " + e.what());
  }
  rows_ = static_cast<std::size_t>(rec.r.size());
  for (Eigen::Index j = 0; j < rec.y.size(); ++j) {
    time_.push_back(rec.y_time(j));
    phase_.push_back(rec.y(j));
    const double row = std::floor(rec.y_time(j) / period_s + kRowTolerance);
    row_.push_back(row <= 0.0 ? 0 : static_cast<std::size_t>(row));
  }
}

void ReplayDriver::tick(double /*command_v*/, std::vector<sim::CamMeasurement>& measurements) {
  const auto rows = static_cast<std::int64_t>(rows_);
  if (!loop_ && ticks_ >= rows) {  // past the end: silent
    ++ticks_;
    return;
  }
  const std::int64_t pass = ticks_ / rows;
  const auto row = static_cast<std::size_t>(ticks_ % rows);
  if (row == 0) next_ = 0;
  // Pass 0 adds exactly 0.0: the recorded times come out bit for bit.
  const double offset = static_cast<double>(pass * rows) * period_s_;
  for (; next_ < row_.size() && row_[next_] <= row; ++next_) {
    measurements.push_back({time_[next_] + offset, phase_[next_]});
  }
  ++ticks_;
}

bool ReplayDriver::restart(std::uint64_t /*seed*/) {
  ticks_ = 0;
  next_ = 0;
  return true;
}

std::optional<std::string> ReplayDriver::exhausted() const {
  if (loop_ || ticks_ < static_cast<std::int64_t>(rows_)) return std::nullopt;
  return "the replay of " + name_ + " ended after its " + std::to_string(rows_) + " ticks";
}

}  // namespace vvt::agent
