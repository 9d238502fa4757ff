// The agent's tick without threads: an experiment's batches are contiguous and add up to the
// plan's record (checksum included), a bad measurement hands the loop to the PI within one tick
// and fails the experiment, and deployments are validated, acknowledged and bumpless.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>

#include "bench_loop.hpp"
#include "fault_injecting_driver.hpp"
#include "outbox.hpp"
#include "sim_driver.hpp"
#include "vvt/control/pi_controller.hpp"
#include "vvt/sim/experiment_runner.hpp"

namespace vvt::agent {
namespace {

namespace aa = api::agent;

template <class T>
std::vector<T> take(BenchLoop& loop) {
  std::vector<T> out;
  for (auto& m : loop.outbox()) {
    if (auto* x = std::get_if<T>(&m)) out.push_back(*x);
  }
  return out;
}

sim::ExperimentPlan short_prbs() {
  sim::ExperimentPlan plan;
  sim::PrbsIdPlan p;
  p.prbs_order = 8;
  p.settle_s = 0.5;
  plan.kind = p;
  return plan;
}

TEST(BenchLoop, ExperimentBatchesAreContiguousAndMatchTheChecksum) {
  SimDriver driver({}, 4, 0.005);
  BenchLoop loop(driver, {});
  for (int k = 0; k < 100; ++k) loop.tick();  // idle under the baseline PI first
  ASSERT_FALSE(loop.start_experiment(1, short_prbs()));
  EXPECT_TRUE(loop.start_experiment(2, short_prbs()).has_value());  // busy
  const long expected = sim::recorded_ticks(short_prbs(), 0.005);
  for (int k = 0; k < 100 + expected + 10 && loop.experiment_running(); ++k) loop.tick();
  ASSERT_FALSE(loop.experiment_running());
  const auto batches = take<aa::Samples>(loop);
  const auto done = take<aa::ExperimentDone>(loop);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].status, "complete");
  EXPECT_EQ(done[0].tick_count, expected);
  long next = 0;
  double last_t = -1.0;
  aa::SampleChecksum sum;
  std::int64_t measurements = 0;
  for (const auto& b : batches) {
    EXPECT_EQ(b.first_tick, next);
    EXPECT_LE(b.r.size(), 10u);
    next += static_cast<long>(b.r.size());
    for (std::size_t i = 0; i < b.r.size(); ++i) sum.add_tick(b.r[i], b.u[i]);
    for (std::size_t i = 0; i < b.y.size(); ++i) {
      EXPECT_GT(b.y_time[i], last_t);
      last_t = b.y_time[i];
      sum.add_measurement(b.y_time[i], b.y[i]);
      ++measurements;
    }
  }
  EXPECT_EQ(next, expected);
  EXPECT_EQ(sum.hex(), done[0].checksum);
  EXPECT_EQ(measurements, done[0].measurement_count);
  EXPECT_LT(last_t, 0.005 * static_cast<double>(expected));
  // 1500 rpm: a cam event every 4 ticks.
  EXPECT_NEAR(static_cast<double>(measurements), static_cast<double>(expected) / 4.0, 2.0);
}

// Live frames tell an experiment's settling, its recorded ticks (with their record index) and
// the idle loop apart, so that a subscriber can follow one experiment's samples exactly.
TEST(BenchLoop, LiveFramesCarryTheExperimentAndTheRecordIndex) {
  SimDriver driver({}, 4, 0.005);
  BenchLoop loop(driver, {});
  for (int k = 0; k < 30; ++k) loop.tick();
  ASSERT_FALSE(loop.start_experiment(5, short_prbs()));
  while (loop.experiment_running()) loop.tick();
  for (int k = 0; k < 30; ++k) loop.tick();
  std::vector<double> r, u;
  for (const auto& b : take<aa::Samples>(loop)) {
    r.insert(r.end(), b.r.begin(), b.r.end());
    u.insert(u.end(), b.u.begin(), b.u.end());
  }
  long idle = 0, settling = 0, next_k = 0;
  for (const auto& t : take<aa::Telemetry>(loop)) {
    if (!t.experiment_id) {
      idle += static_cast<long>(t.r.size());
      continue;
    }
    EXPECT_EQ(*t.experiment_id, 5);
    if (!t.first_tick) {
      EXPECT_EQ(next_k, 0) << "settling after the record started";
      settling += static_cast<long>(t.r.size());
      continue;
    }
    EXPECT_EQ(*t.first_tick, next_k);
    for (std::size_t i = 0; i < t.r.size(); ++i) {
      const auto k = static_cast<std::size_t>(next_k) + i;
      ASSERT_LT(k, r.size());
      EXPECT_EQ(t.r[i], r[k]);  // the very samples that are stored
      EXPECT_EQ(t.u[i], u[k]);
    }
    next_k += static_cast<long>(t.r.size());
  }
  EXPECT_EQ(settling, 100);  // 0.5 s
  EXPECT_EQ(next_k, static_cast<long>(r.size()));
  EXPECT_GE(idle, 40);  // the last frame of idle ticks may still be open
}

TEST(BenchLoop, NonFiniteMeasurementFallsBackOnTheTickItArrivesAndFailsTheExperiment) {
  FaultInjectingDriver driver(std::make_unique<SimDriver>(sim::OperatingPoint{}, 4, 0.005), 1.0,
                              std::numeric_limits<double>::quiet_NaN(), false);
  BenchLoop loop(driver, {});
  ASSERT_FALSE(loop.start_experiment(1, short_prbs()));
  std::int64_t first_nan_tick = -1;
  for (int k = 0; k < 400; ++k) {
    loop.tick();
    if (first_nan_tick < 0 && std::isnan(loop.held_measurement())) first_nan_tick = loop.ticks();
    if (!take<aa::Fault>(loop).empty()) break;
  }
  const auto faults = take<aa::Fault>(loop);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0].reason, "measurement_non_finite");
  // The NaN held after tick n is used (and caught) in tick n + 1.
  EXPECT_EQ(faults[0].tick, first_nan_tick);
  EXPECT_TRUE(std::isfinite(loop.last_command()));
  const auto done = take<aa::ExperimentDone>(loop);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].status, "failed");
  EXPECT_NE(done[0].reason.find("measurement_non_finite"), std::string::npos);
}

TEST(BenchLoop, SilentSensorIsStaleAfterThreeCamPeriods) {
  FaultInjectingDriver driver(std::make_unique<SimDriver>(sim::OperatingPoint{}, 4, 0.005), 1.0,
                              0.0, true);
  BenchLoop loop(driver, {});
  long silent_from = -1;
  for (int k = 0; k < 400 && take<aa::Fault>(loop).empty(); ++k) {
    loop.tick();
    if (silent_from < 0 && driver.time_s() >= 1.0) silent_from = loop.ticks();
  }
  const auto faults = take<aa::Fault>(loop);
  ASSERT_EQ(faults.size(), 1u);
  EXPECT_EQ(faults[0].reason, "measurement_stale");
  // 3 cam periods of 4 ticks at 1500 rpm, counted from the last event before the silence.
  EXPECT_GE(faults[0].tick - silent_from, 9);
  EXPECT_LE(faults[0].tick - silent_from, 14);
}

TEST(BenchLoop, DeploymentIsAcknowledgedValidatedAndBumpless) {
  SimDriver driver({}, 4, 0.005);
  BenchLoop loop(driver, {});
  for (int k = 0; k < 400; ++k) loop.tick();
  const double before = loop.last_command();
  const double error = 0.0 - loop.held_measurement();  // idle reference 0 deg
  loop.deploy(3, 3, control::pi_controller(0.1, 0.05, 0.005));
  loop.tick();
  // Bumpless: the new PI starts from the last command; the only change is its own action on the
  // error of this tick (Tustin: Kp + Ki T / 2).
  EXPECT_NEAR(loop.last_command(), before + (0.1 + 0.05 * 0.0025) * error, 1e-9);
  auto acks = take<aa::ControllerAck>(loop);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_TRUE(acks[0].accepted);
  EXPECT_EQ(loop.controller_version(), 3);
  loop.outbox().clear();
  loop.deploy(4, 4, control::pi_controller(0.1, 0.05, 0.01));  // sampled at 10 ms: refused
  acks = take<aa::ControllerAck>(loop);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_FALSE(acks[0].accepted);
  EXPECT_NE(acks[0].reason.find("sample time"), std::string::npos) << acks[0].reason;
  EXPECT_EQ(loop.controller_version(), 3);  // the running one stays
}

TEST(Outbox, ResendsUnacknowledgedAfterReconnectAndRenumbersFromTheServer) {
  Outbox box;
  for (int i = 0; i < 5; ++i) box.add(aa::Fault{0, "measurement_stale", i, std::nullopt, 0});
  box.rebase(10);  // the server has applied 10 messages of an earlier run of this agent
  auto first = box.next_to_send(100);
  ASSERT_TRUE(first);
  EXPECT_EQ(aa::sequence_number(aa::decode_agent_message(*first)), 11);
  box.next_to_send(100);
  box.ack(11);
  box.link_lost();
  box.rebase(11);
  const auto again = box.next_to_send(100);
  EXPECT_EQ(aa::sequence_number(aa::decode_agent_message(*again)), 12);
  EXPECT_EQ(box.unacked(), 4u);
  int sent = 1;
  while (box.next_to_send(2)) ++sent;
  EXPECT_EQ(sent, 2);  // the window
}

}  // namespace
}  // namespace vvt::agent

namespace vvt::agent {
namespace {

TEST(Outbox, UnsentBatchesOfOneExperimentMergeIntoOneFrame) {
  Outbox box;
  api::agent::Samples a;
  a.experiment_id = 1;
  a.first_tick = 0;
  a.r = {1, 2};
  a.u = {3, 4};
  api::agent::Samples b = a;
  b.first_tick = 2;
  b.y_time = {0.011};
  b.y = {5};
  box.add(a);
  box.add(b);
  EXPECT_EQ(box.unacked(), 1u);
  const auto frame = box.next_to_send(10);
  ASSERT_TRUE(frame);
  const auto merged = std::get<api::agent::Samples>(api::agent::decode_agent_message(*frame));
  EXPECT_EQ(merged.r, (std::vector<double>{1, 2, 1, 2}));
  EXPECT_EQ(merged.y, (std::vector<double>{5}));
  api::agent::Samples c = a;
  c.first_tick = 4;
  box.add(c);  // the merged one went out: a new frame
  EXPECT_EQ(box.unacked(), 2u);
}

}  // namespace
}  // namespace vvt::agent

namespace vvt::agent {
namespace {

// A seeded experiment on a simulated bench is what the simulator gives for that plan, operating
// point and seed, sample for sample, whatever the bench did before.
TEST(BenchLoop, SeededExperimentOnASimulatedBenchIsTheSimulatorsBitForBit) {
  sim::OperatingPoint op;
  op.rpm = 1000.0;
  op.oil_psi = 45.0;
  SimDriver driver(op, 99, 0.005);
  BenchLoop loop(driver, {});
  for (int k = 0; k < 250; ++k) loop.tick();  // idle first: state that must not leak in
  const sim::ExperimentPlan plan = short_prbs();
  ASSERT_FALSE(loop.start_experiment(5, plan, 17));
  for (int k = 0; k < 20000 && loop.experiment_running(); ++k) loop.tick();
  ASSERT_FALSE(loop.experiment_running());
  std::vector<double> r, u, t, y;
  for (const auto& b : take<api::agent::Samples>(loop)) {
    r.insert(r.end(), b.r.begin(), b.r.end());
    u.insert(u.end(), b.u.begin(), b.u.end());
    t.insert(t.end(), b.y_time.begin(), b.y_time.end());
    y.insert(y.end(), b.y.begin(), b.y.end());
  }
  sim::SimulationSetup setup;
  setup.operating_point = op;
  setup.seed = 17;
  const auto reference = sim::run_experiment(plan, setup);
  ASSERT_EQ(static_cast<Eigen::Index>(r.size()), reference.record.r.size());
  ASSERT_EQ(static_cast<Eigen::Index>(y.size()), reference.record.y.size());
  for (std::size_t k = 0; k < r.size(); ++k) {
    ASSERT_EQ(r[k], reference.record.r(static_cast<Eigen::Index>(k))) << k;
    ASSERT_EQ(u[k], reference.record.u(static_cast<Eigen::Index>(k))) << k;
  }
  for (std::size_t k = 0; k < y.size(); ++k) {
    ASSERT_EQ(t[k], reference.record.y_time(static_cast<Eigen::Index>(k))) << k;
    ASSERT_EQ(y[k], reference.record.y(static_cast<Eigen::Index>(k))) << k;
  }
}

// What the link does (the schedule prepared on the network thread) starts the very experiment
// that the plan does; a plan prepared for another period, or an invalid one, never starts.
TEST(BenchLoop, APreparedPlanStartsTheSameExperimentAndOneForAnotherPeriodIsRefused) {
  auto record = [](bool prepared) {
    SimDriver driver({}, 3, 0.005);
    BenchLoop loop(driver, {});
    for (int k = 0; k < 50; ++k) loop.tick();
    const auto refused = prepared
                             ? loop.start_experiment(7, BenchLoop::prepare(short_prbs(), 0.005), 11)
                             : loop.start_experiment(7, short_prbs(), 11);
    EXPECT_FALSE(refused) << *refused;
    while (loop.experiment_running()) loop.tick();
    std::vector<double> out;
    for (const auto& b : take<api::agent::Samples>(loop)) {
      out.insert(out.end(), b.r.begin(), b.r.end());
      out.insert(out.end(), b.u.begin(), b.u.end());
      out.insert(out.end(), b.y.begin(), b.y.end());
    }
    return out;
  };
  const auto via_plan = record(false);
  EXPECT_GT(via_plan.size(), 500u);
  EXPECT_EQ(record(true), via_plan);

  SimDriver driver({}, 3, 0.005);
  BenchLoop loop(driver, {});
  const auto refused = loop.start_experiment(1, BenchLoop::prepare(short_prbs(), 0.01), 1);
  ASSERT_TRUE(refused.has_value());
  EXPECT_NE(refused->find("period"), std::string::npos) << *refused;
  EXPECT_FALSE(loop.experiment_running());
  sim::ExperimentPlan bad = short_prbs();
  std::get<sim::PrbsIdPlan>(bad.kind).prbs_order = 0;
  EXPECT_THROW(BenchLoop::prepare(bad, 0.005), std::exception);
}

}  // namespace
}  // namespace vvt::agent

namespace vvt::agent {
namespace {

std::filesystem::path fresh_dir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             (name + "-" + std::to_string(::getpid()) + "-" + std::to_string(std::rand()));
  std::filesystem::remove_all(dir);
  return dir;
}

api::agent::AgentMessage fault_at(std::int64_t tick) {
  return api::agent::Fault{0, "measurement_stale", tick, std::nullopt, 0};
}

// Beyond the memory bound, messages go to spool files and come back in order as the server
// acknowledges; nothing is lost or reordered, and a restarted agent resends what it spooled.
TEST(Outbox, SpoolsBeyondTheMemoryBoundAndSurvivesARestart) {
  const auto dir = fresh_dir("vvt-spool");
  std::vector<std::int64_t> delivered;
  {
    Outbox box(dir, 4);
    for (int i = 0; i < 10; ++i) box.add(fault_at(i));
    EXPECT_EQ(box.unacked(), 10u);
    EXPECT_EQ(box.spooled(), 6u);
    box.rebase(0);
    // Deliver three, acknowledging each.
    for (int i = 0; i < 3; ++i) {
      const auto text = box.next_to_send(1);
      ASSERT_TRUE(text);
      const auto m = api::agent::decode_agent_message(*text);
      delivered.push_back(std::get<api::agent::Fault>(m).tick);
      box.ack(*api::agent::sequence_number(m));
    }
  }  // the agent stops: 7 left, some of them only in memory (lost) and the rest spooled
  Outbox again(dir, 4);
  const std::size_t kept = again.unacked();
  EXPECT_GT(kept, 0u);
  again.rebase(3);
  std::int64_t expected_seq = 4;
  std::int64_t last_tick = delivered.back();
  while (auto text = again.next_to_send(100)) {
    const auto m = api::agent::decode_agent_message(*text);
    EXPECT_EQ(*api::agent::sequence_number(m), expected_seq++);
    const auto tick = std::get<api::agent::Fault>(m).tick;
    EXPECT_GT(tick, last_tick);  // in order, after what was delivered
    last_tick = tick;
    again.ack(*api::agent::sequence_number(m));
  }
  EXPECT_EQ(last_tick, 9);  // the newest message came back from the spool
  EXPECT_EQ(again.unacked(), 0u);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vvt::agent
