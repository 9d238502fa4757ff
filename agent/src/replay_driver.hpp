#pragma once
// A recorded experiment played back as a bench (--driver replay --replay FILE.csv): the experiment
// CSV that vvtctl simulate writes and POST /api/v1/experiments imports (api/experiment_csv.hpp).
// Tick k after a (re)start plays row k of the file: the cam measurements recorded during that
// tick arrive at their recorded times (y_t, or the row's t), whatever the loop commands; the
// commands change nothing. restart() (every commanded experiment) rewinds to the first row, so
// an experiment with settle_s 0 records exactly the file's measurements, times and values; its r
// and u are what the agent's loop computed on them (the file's own when the plan is the file's).
//
// The operating point is the file's (# rpm, # oil_psi, # oil_temp_c) where it has one, else the
// given one; it cannot be moved. The guard's range is the phaser's, as on the bench: a recording
// that leaves it trips the guard as the bench would have.
//
// End of the file. By default the recording plays once, like a tape: a bench user replays a
// recording to get that recording, not more. When it runs out the driver delivers no further
// measurements and exhausted() says so; the loop then ends a running experiment as "stopped"
// (its reason names the replay) instead of recording ticks without data, and the idle loop's
// staleness guard hands the bench to the baseline PI and stores a measurement_stale fault, as
// for a real bench whose sensor went silent, so the server shows that no data comes any more.
// Nothing is invented past the end (holding the last value would fake a frozen sensor; wrapping
// round would splice a phase jump into an experiment). With loop (--replay-loop) the file
// starts again after its last row, times continuing, for soak tests of a deployment path.

#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "driver.hpp"

namespace vvt::agent {

class ReplayDriver final : public Driver {
 public:
  // Throws std::runtime_error naming the file (and line) if it cannot be read as an experiment
  // CSV, holds no measurement, or was recorded at another control period than period_s.
  ReplayDriver(const std::string& path, const sim::OperatingPoint& fallback, double period_s,
               bool loop);
  ReplayDriver(std::istream&& csv, const std::string& name, const sim::OperatingPoint& fallback,
               double period_s, bool loop);

  std::string_view name() const override { return "replay"; }
  void tick(double command_v, std::vector<sim::CamMeasurement>& measurements) override;
  double time_s() const override { return static_cast<double>(ticks_) * period_s_; }
  sim::OperatingPoint operating_point() const override { return op_; }
  bool restart(std::uint64_t seed) override;  // rewinds; the seed plays no part
  double measurement_min_deg() const override { return -5.0; }
  double measurement_max_deg() const override { return 35.0; }
  std::optional<std::string> exhausted() const override;

  std::int64_t rows() const { return static_cast<std::int64_t>(rows_); }
  std::size_t measurement_count() const { return phase_.size(); }

 private:
  std::string name_;
  sim::OperatingPoint op_;
  double period_s_;
  bool loop_;
  std::size_t rows_ = 0;
  std::vector<double> time_, phase_;  // measurement times (s from the first row) and values
  std::vector<std::size_t> row_;      // the row (tick) each measurement arrives in
  std::int64_t ticks_ = 0;            // since the last (re)start, over every pass
  std::size_t next_ = 0;              // next measurement of the current pass
};

}  // namespace vvt::agent
