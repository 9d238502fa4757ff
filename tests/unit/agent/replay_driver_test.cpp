// The replay driver: a recorded experiment CSV comes back tick by tick with its measurements at
// their recorded times whatever the loop commands, ends (or loops) at the end of the file as
// documented in replay_driver.hpp, and a commanded experiment on it stores exactly the file's
// measurements.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "bench_loop.hpp"
#include "fault_injecting_driver.hpp"
#include "replay_driver.hpp"
#include "vvt/api/experiment_csv.hpp"
#include "vvt/sim/experiment_runner.hpp"

namespace vvt::agent {
namespace {

namespace aa = api::agent;

sim::ExperimentPlan prbs(int order, double settle_s) {
  sim::ExperimentPlan plan;
  sim::PrbsIdPlan p;
  p.prbs_order = order;
  p.settle_s = settle_s;
  plan.kind = p;
  return plan;
}

// What vvtctl simulate writes for the plan: measurements off the 5 ms grid, so with y_t.
std::string recorded_csv(const sim::ExperimentPlan& plan, double rpm = 1500.0) {
  sim::SimulationSetup setup;
  setup.operating_point.rpm = rpm;
  setup.seed = 9;
  const auto result = sim::run_experiment(plan, setup);
  api::ExperimentMetadata meta;
  meta.rpm = rpm;
  meta.oil_psi = 60.0;
  meta.kp = 0.1;
  std::ostringstream out;
  api::write_experiment_csv(out, meta, result.record, !result.measurements_on_grid);
  return out.str();
}

api::ExperimentCsv parsed(const std::string& csv) {
  std::istringstream in(csv);
  return api::read_experiment_csv(in);
}

ReplayDriver replay(const std::string& csv, bool loop = false) {
  return ReplayDriver(std::istringstream(csv), "test.csv", sim::OperatingPoint{}, 0.005, loop);
}

TEST(ReplayDriver, PlaysTheFilesMeasurementsAtTheirRecordedTimesWhateverTheCommand) {
  const std::string csv = recorded_csv(prbs(7, 0.0));
  const auto file = parsed(csv);
  auto a = replay(csv);
  auto b = replay(csv);
  std::vector<sim::CamMeasurement> from_a, from_b, tick_out;
  for (Eigen::Index k = 0; k < file.record.r.size(); ++k) {
    tick_out.clear();
    a.tick(k % 2 == 0 ? 0.0 : 5.0, tick_out);  // commands that would swing the phaser
    for (const auto& m : tick_out) {
      // Each arrives in the tick that holds its time.
      EXPECT_GE(m.time_s, 0.005 * static_cast<double>(k) - 1e-9);
      EXPECT_LT(m.time_s, 0.005 * static_cast<double>(k + 1));
      from_a.push_back(m);
    }
    b.tick(2.5, from_b);
  }
  ASSERT_EQ(from_a.size(), static_cast<std::size_t>(file.record.y.size()));
  ASSERT_EQ(from_b.size(), from_a.size());
  for (std::size_t j = 0; j < from_a.size(); ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    EXPECT_EQ(from_a[j].time_s, file.record.y_time(i));  // bit for bit
    EXPECT_EQ(from_a[j].phase_deg, file.record.y(i));
    EXPECT_EQ(from_b[j].time_s, from_a[j].time_s);
    EXPECT_EQ(from_b[j].phase_deg, from_a[j].phase_deg);
  }
  EXPECT_DOUBLE_EQ(a.time_s(), 0.005 * static_cast<double>(file.record.r.size()));
}

TEST(ReplayDriver, FallsSilentAtTheEndOfTheFileAndRewindsOnRestart) {
  const std::string csv = recorded_csv(prbs(6, 0.0));
  auto d = replay(csv);
  std::vector<sim::CamMeasurement> out;
  for (std::int64_t k = 0; k < d.rows(); ++k) {
    EXPECT_FALSE(d.exhausted()) << k;
    d.tick(2.5, out);
  }
  ASSERT_TRUE(d.exhausted());
  EXPECT_NE(d.exhausted()->find("replay of test.csv ended"), std::string::npos);
  const auto played = out.size();
  for (int k = 0; k < 100; ++k) d.tick(2.5, out);
  EXPECT_EQ(out.size(), played);  // nothing past the end
  EXPECT_TRUE(d.restart(42));
  EXPECT_FALSE(d.exhausted());
  EXPECT_DOUBLE_EQ(d.time_s(), 0.0);
  std::vector<sim::CamMeasurement> again;
  for (std::int64_t k = 0; k < d.rows(); ++k) d.tick(0.0, again);
  ASSERT_EQ(again.size(), played);
  for (std::size_t j = 0; j < played; ++j) EXPECT_EQ(again[j].phase_deg, out[j].phase_deg);
}

TEST(ReplayDriver, LoopModeStartsTheFileAgainWithTimesContinuing) {
  const std::string csv = recorded_csv(prbs(6, 0.0));
  auto d = replay(csv, true);
  std::vector<sim::CamMeasurement> first, second;
  for (std::int64_t k = 0; k < d.rows(); ++k) d.tick(2.5, first);
  EXPECT_FALSE(d.exhausted());
  for (std::int64_t k = 0; k < d.rows(); ++k) d.tick(2.5, second);
  ASSERT_EQ(second.size(), first.size());
  const double length = 0.005 * static_cast<double>(d.rows());
  for (std::size_t j = 0; j < first.size(); ++j) {
    EXPECT_NEAR(second[j].time_s, first[j].time_s + length, 1e-9);
    EXPECT_EQ(second[j].phase_deg, first[j].phase_deg);
  }
  EXPECT_GT(second.front().time_s, first.back().time_s);
}

TEST(ReplayDriver, TakesTheFilesOperatingPointAndRefusesWhatItCannotPlay) {
  const auto d = replay(recorded_csv(prbs(6, 0.0), 1200.0));
  EXPECT_DOUBLE_EQ(d.operating_point().rpm, 1200.0);
  EXPECT_FALSE(d.can_set_operating_point());
  const std::string ten_ms = "# input_period_s: 0.01\nt,r,u,y\n0,1,2,3\n0.01,1,2,\n";
  try {
    replay(ten_ms);
    FAIL() << "a 10 ms recording was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("period"), std::string::npos) << e.what();
  }
  EXPECT_THROW(replay("t,r,u,y\n0,1,2,\n0.005,1,2,\n"), std::runtime_error);  // no measurement
  EXPECT_THROW(replay("t,r,u,y\n0,1,2,x\n"), std::runtime_error);             // bad CSV
  try {
    ReplayDriver("/nonexistent/rec.csv", {}, 0.005, false);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rec.csv"), std::string::npos);
  }
}

template <class T>
std::vector<T> outputs(BenchLoop& loop) {
  std::vector<T> out;
  for (auto& m : loop.outbox()) {
    if (auto* x = std::get_if<T>(&m)) out.push_back(*x);
  }
  return out;
}

// The file's plan run again on its replay: the measurements stored are the file's, and the loop,
// fed the same measurements, recomputes the file's commands.
TEST(ReplayDriver, ACommandedExperimentRecordsExactlyTheFile) {
  const auto plan = prbs(7, 0.0);
  const std::string csv = recorded_csv(plan);
  const auto file = parsed(csv);
  auto driver = replay(csv);
  BenchLoop loop(driver, {});
  for (int k = 0; k < 57; ++k) loop.tick();  // idle somewhere in the file
  ASSERT_FALSE(loop.start_experiment(1, plan, 3));
  for (int k = 0; k < 2 * driver.rows() && loop.experiment_running(); ++k) loop.tick();
  ASSERT_FALSE(loop.experiment_running());
  const auto done = outputs<aa::ExperimentDone>(loop);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].status, "complete") << done[0].reason;
  EXPECT_EQ(done[0].tick_count, driver.rows());
  std::vector<double> y_time, y, u;
  for (const auto& b : outputs<aa::Samples>(loop)) {
    y_time.insert(y_time.end(), b.y_time.begin(), b.y_time.end());
    y.insert(y.end(), b.y.begin(), b.y.end());
    u.insert(u.end(), b.u.begin(), b.u.end());
  }
  ASSERT_EQ(y.size(), static_cast<std::size_t>(file.record.y.size()));
  EXPECT_EQ(done[0].measurement_count, file.record.y.size());
  for (std::size_t j = 0; j < y.size(); ++j) {
    EXPECT_EQ(y_time[j], file.record.y_time(static_cast<Eigen::Index>(j)));
    EXPECT_EQ(y[j], file.record.y(static_cast<Eigen::Index>(j)));
  }
  ASSERT_EQ(u.size(), static_cast<std::size_t>(file.record.u.size()));
  for (std::size_t k = 0; k < u.size(); ++k) {
    EXPECT_NEAR(u[k], file.record.u(static_cast<Eigen::Index>(k)), 1e-8) << k;
  }
}

TEST(ReplayDriver, AnExperimentLongerThanTheFileStopsAtItsEndAndTheGuardTakesOver) {
  auto plan = prbs(6, 0.0);
  const std::string csv = recorded_csv(plan);
  auto driver = replay(csv);
  BenchLoop loop(driver, {});
  plan.duration_s = 0.005 * static_cast<double>(driver.rows()) + 2.0;
  ASSERT_FALSE(loop.start_experiment(2, plan, 1));
  for (int k = 0; k < 2 * driver.rows() && loop.experiment_running(); ++k) loop.tick();
  ASSERT_FALSE(loop.experiment_running());
  const auto done = outputs<aa::ExperimentDone>(loop);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].status, "stopped");
  EXPECT_NE(done[0].reason.find("replay"), std::string::npos) << done[0].reason;
  EXPECT_EQ(done[0].tick_count, driver.rows());  // every row, and no tick without data
  // No faults while the file played; then the silent bench falls back like a dead sensor.
  EXPECT_TRUE(outputs<aa::Fault>(loop).empty());
  for (int k = 0; k < 100; ++k) loop.tick();
  const auto faults = outputs<aa::Fault>(loop);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0].reason, "measurement_stale");
  EXPECT_FALSE(faults[0].experiment_id.has_value());
}

// --inject-fault on a replay bench (it used to reach only the sim driver): from the fault's time
// on, the file's measurements read NaN, or none arrive; before it they are the file's.
TEST(FaultInjectingDriver, ReplacesOrSilencesTheReplayedMeasurementsFromItsTime) {
  const std::string csv = recorded_csv(prbs(7, 0.0));
  const auto file = parsed(csv);
  for (const bool silent : {false, true}) {
    FaultInjectingDriver driver(std::make_unique<ReplayDriver>(replay(csv)), 1.0,
                                std::numeric_limits<double>::quiet_NaN(), silent);
    EXPECT_EQ(driver.name(), "replay");
    std::vector<sim::CamMeasurement> got;
    for (int k = 0; k < 400; ++k) driver.tick(0.0, got);  // 2 s
    Eigen::Index j = 0;
    for (const auto& m : got) {
      if (m.time_s < 1.0) {
        ASSERT_EQ(m.time_s, file.record.y_time(j));
        ASSERT_EQ(m.phase_deg, file.record.y(j));
        ++j;
      } else {
        EXPECT_FALSE(silent) << "a measurement at " << m.time_s << " s";
        EXPECT_TRUE(std::isnan(m.phase_deg));
      }
    }
    EXPECT_GT(j, 40);  // 1 s at 1500 rpm: 50 cam events
    // From 1 s to the file's end (it is 1.27 s long): as many as the file has, all NaN.
    Eigen::Index in_file_after = 0;
    for (Eigen::Index i = 0; i < file.record.y.size(); ++i) {
      in_file_after += file.record.y_time(i) >= 1.0 ? 1 : 0;
    }
    ASSERT_GT(in_file_after, 5);
    EXPECT_EQ(static_cast<Eigen::Index>(got.size()) - j, silent ? 0 : in_file_after);
  }
}

TEST(FaultInjectingDriver, AReplayBenchFallsBackToThePiOnTheInjectedNan) {
  const std::string csv = recorded_csv(prbs(7, 0.0));
  FaultInjectingDriver driver(std::make_unique<ReplayDriver>(replay(csv)), 1.0,
                              std::numeric_limits<double>::quiet_NaN(), false);
  BenchLoop loop(driver, {});
  std::vector<aa::Fault> faults;
  for (int k = 0; k < 400 && faults.empty(); ++k) {
    loop.tick();
    for (auto& message : loop.outbox()) {
      if (auto* f = std::get_if<aa::Fault>(&message)) faults.push_back(*f);
    }
    loop.outbox().clear();  // as the link does once it has queued them
  }
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0].reason, "measurement_non_finite");
  EXPECT_GE(faults[0].tick, 200);  // not before the fault's time
  EXPECT_TRUE(std::isfinite(loop.last_command()));
}

}  // namespace
}  // namespace vvt::agent
