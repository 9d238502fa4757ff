// The fleet's loop threads: every bench ticks once per deadline and never before it, a command
// reaches the bench it was posted to (and its output comes back from that bench only), and each
// bench's jitter is the lateness of its own tick start, which grows with the benches ticked
// before it in a round. Real threads and the steady clock; each bound holds on a loaded machine.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "bench_loop.hpp"
#include "bench_slot.hpp"
#include "loop_scheduler.hpp"

namespace vvt::agent {
namespace {

using SteadyClock = std::chrono::steady_clock;
namespace aa = api::agent;

// A bench without a plant: records when and on which thread each tick ran, and can take a fixed
// (wall-clock, busy) time per tick.
class RecordingDriver final : public Driver {
 public:
  explicit RecordingDriver(std::chrono::microseconds busy = {}) : busy_(busy) {
    times_.reserve(4096);
  }
  std::string_view name() const override { return "recording"; }
  void tick(double, std::vector<sim::CamMeasurement>&) override {
    const auto start = SteadyClock::now();
    times_.push_back(start);
    threads_.push_back(std::this_thread::get_id());
    while (SteadyClock::now() - start < busy_) {
    }
    time_ += 0.005;
  }
  double time_s() const override { return time_; }
  sim::OperatingPoint operating_point() const override { return {}; }
  double measurement_min_deg() const override { return -10.0; }
  double measurement_max_deg() const override { return 50.0; }

  std::vector<SteadyClock::time_point> times_;
  std::vector<std::thread::id> threads_;

 private:
  std::chrono::microseconds busy_;
  double time_ = 0.0;
};

struct TestFleet {
  TestFleet(std::size_t n, std::chrono::microseconds busy) {
    for (std::size_t i = 0; i < n; ++i) {
      drivers.push_back(std::make_unique<RecordingDriver>(busy));
      loops.push_back(std::make_unique<BenchLoop>(*drivers.back(), BenchLoopOptions{}));
      slots.push_back(std::make_unique<BenchSlot>(*loops.back()));
    }
  }
  // Schedulers over the slots as vvt-agent spreads them.
  void schedule(std::size_t threads, double period_s) {
    for (const auto& share : spread_benches(slots.size(), threads)) {
      std::vector<BenchSlot*> mine;
      for (const std::size_t i : share) mine.push_back(slots[i].get());
      schedulers.push_back(std::make_unique<LoopScheduler>(mine, period_s, 1.0, false));
      shares.push_back(share);
    }
  }
  void start() {
    started = SteadyClock::now();
    for (auto& s : schedulers) s->start();
  }
  void stop() {
    for (auto& s : schedulers) s->stop();
    stopped = SteadyClock::now();
  }

  std::vector<std::unique_ptr<RecordingDriver>> drivers;
  std::vector<std::unique_ptr<BenchLoop>> loops;
  std::vector<std::unique_ptr<BenchSlot>> slots;
  std::vector<std::unique_ptr<LoopScheduler>> schedulers;  // destroyed (stopped) first
  std::vector<std::vector<std::size_t>> shares;
  SteadyClock::time_point started, stopped;
};

TEST(LoopScheduler, SpreadsBenchesRoundRobinOverAtMostTheThreads) {
  using Shares = std::vector<std::vector<std::size_t>>;
  EXPECT_EQ(spread_benches(5, 2), (Shares{{0, 2, 4}, {1, 3}}));
  EXPECT_EQ(spread_benches(2, 8), (Shares{{0}, {1}}));
  EXPECT_EQ(spread_benches(3, 1), (Shares{{0, 1, 2}}));
  EXPECT_EQ(spread_benches(3, 0), (Shares{{0, 1, 2}}));
  EXPECT_TRUE(spread_benches(0, 2).empty());
}

TEST(LoopScheduler, EveryBenchTicksOncePerDeadlineOnItsOwnThread) {
  const double period_s = 0.002;
  const auto period = std::chrono::microseconds(2000);
  TestFleet fleet(7, {});
  fleet.schedule(2, period_s);
  ASSERT_EQ(fleet.schedulers.size(), 2u);
  fleet.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  fleet.stop();
  const auto elapsed = fleet.stopped - fleet.started;
  const auto most = elapsed / period;  // deadlines that passed while it ran
  std::vector<std::thread::id> thread_of(fleet.schedulers.size());
  for (std::size_t s = 0; s < fleet.schedulers.size(); ++s) {
    const std::int64_t rounds = fleet.schedulers[s]->rounds();
    EXPECT_LE(rounds, most);
    EXPECT_GE(rounds, most / 4) << "the scheduler hardly ran";
    for (const std::size_t i : fleet.shares[s]) {
      const RecordingDriver& d = *fleet.drivers[i];
      // Once per round: every bench of a scheduler ticked as often as it has rounds.
      ASSERT_EQ(static_cast<std::int64_t>(d.times_.size()), rounds) << "bench " << i;
      EXPECT_EQ(fleet.loops[i]->ticks(), rounds);
      // Never early: tick k (from 0) runs at or after the (k+1)-th deadline from the start, so
      // no deadline is served twice.
      for (std::size_t k = 0; k < d.times_.size(); ++k) {
        ASSERT_GE(d.times_[k] - fleet.started, static_cast<long>(k + 1) * period)
            << "bench " << i << ", tick " << k;
      }
      if (thread_of[s] == std::thread::id()) thread_of[s] = d.threads_.front();
      for (const auto& t : d.threads_) ASSERT_EQ(t, thread_of[s]) << "bench " << i;
    }
  }
  EXPECT_NE(thread_of[0], thread_of[1]) << "two schedulers, two loop threads";
  EXPECT_NE(thread_of[0], std::this_thread::get_id());
}

TEST(LoopScheduler, CommandsReachTheirBenchAndOutputComesBackFromIt) {
  TestFleet fleet(5, {});
  fleet.schedule(2, 0.002);
  fleet.start();
  std::vector<const BenchLoop*> ran_on(5, nullptr);
  std::vector<std::thread::id> ran_in(5);
  std::vector<int> runs(5, 0);
  for (std::size_t i = 0; i < 5; ++i) {
    fleet.slots[i]->post([&, i](BenchLoop& loop) {
      ran_on[i] = &loop;  // the vectors are not resized while the loop threads run
      ran_in[i] = std::this_thread::get_id();
      ++runs[i];
      loop.outbox().emplace_back(aa::Error{"bench-" + std::to_string(i), "", std::nullopt});
    });
  }
  std::vector<std::vector<std::string>> codes(5);
  const auto give_up = SteadyClock::now() + std::chrono::seconds(10);
  auto all_back = [&] {
    for (const auto& c : codes) {
      if (c.empty()) return false;
    }
    return true;
  };
  while (!all_back() && SteadyClock::now() < give_up) {
    for (std::size_t i = 0; i < 5; ++i) {
      for (auto& m : fleet.slots[i]->take_output()) {
        if (auto* e = std::get_if<aa::Error>(&m)) codes[i].push_back(e->code);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  fleet.stop();
  for (std::size_t i = 0; i < 5; ++i) {
    for (auto& m : fleet.slots[i]->take_output()) {
      if (auto* e = std::get_if<aa::Error>(&m)) codes[i].push_back(e->code);
    }
    EXPECT_EQ(ran_on[i], fleet.loops[i].get()) << "bench " << i;
    EXPECT_EQ(runs[i], 1) << "bench " << i;
    ASSERT_FALSE(fleet.drivers[i]->threads_.empty());
    EXPECT_EQ(ran_in[i], fleet.drivers[i]->threads_.front()) << "run by the bench's loop thread";
    EXPECT_EQ(codes[i], std::vector<std::string>{"bench-" + std::to_string(i)});
  }
}

TEST(LoopScheduler, JitterIsTheLatenessOfEachBenchsOwnTickStart) {
  // One thread, four benches of 400 us each: bench k starts at least k * 400 us late.
  const auto busy = std::chrono::microseconds(400);
  TestFleet fleet(4, busy);
  fleet.schedule(1, 0.005);
  fleet.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  fleet.stop();
  std::vector<aa::LoopStats> stats;
  for (const auto& slot : fleet.slots) stats.push_back(slot->status().loop);
  const std::int64_t rounds = fleet.schedulers[0]->rounds();
  ASSERT_GE(rounds, 10);
  for (std::size_t k = 0; k < stats.size(); ++k) {
    const auto& s = stats[k];
    EXPECT_EQ(s.ticks, rounds) << "bench " << k;
    const double before = static_cast<double>(k) * 400.0;  // the benches ticked before it
    EXPECT_GE(s.jitter_p99_us, before) << "bench " << k;
    EXPECT_GE(s.jitter_max_us, before) << "bench " << k;
    // Its own tick only, not the round up to it.
    EXPECT_GE(s.exec_mean_us, 400.0) << "bench " << k;
    EXPECT_LT(s.exec_mean_us, 1600.0) << "bench " << k;
    if (k > 0) {
      // Round by round bench k starts after bench k-1 has run 400 us: every quantile is later.
      EXPECT_GE(s.jitter_p99_us, stats[k - 1].jitter_p99_us + 400.0) << "bench " << k;
      EXPECT_GE(s.jitter_max_us, stats[k - 1].jitter_max_us + 400.0) << "bench " << k;
    }
  }
}

TEST(LoopScheduler, ARoundPastTheNextDeadlineIsAnOverrunOfEveryBenchWithoutCatchingUp) {
  // Two benches of 1.5 ms on one thread with a 2 ms period: every round ends late.
  TestFleet fleet(2, std::chrono::microseconds(1500));
  fleet.schedule(1, 0.002);
  fleet.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  fleet.stop();
  const auto elapsed = fleet.stopped - fleet.started;
  const std::int64_t rounds = fleet.schedulers[0]->rounds();
  ASSERT_GE(rounds, 5);
  // A round takes 3 ms and the next starts a period after it ended: no burst to catch up.
  EXPECT_LE(rounds, elapsed / std::chrono::microseconds(5000));
  for (const auto& slot : fleet.slots) {
    const auto s = slot->status().loop;
    EXPECT_EQ(s.ticks, rounds);
    EXPECT_EQ(s.overruns, rounds);
  }
}

TEST(LoopScheduler, StatusIsASnapshotOfTheBenchWithItsStatistics) {
  TestFleet fleet(1, {});
  fleet.schedule(1, 0.001);
  EXPECT_EQ(fleet.slots[0]->status().loop.ticks, 0);
  fleet.start();
  const auto give_up = SteadyClock::now() + std::chrono::seconds(10);
  while (fleet.slots[0]->status().loop.ticks == 0 && SteadyClock::now() < give_up) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const auto live = fleet.slots[0]->status();
  fleet.stop();
  EXPECT_GE(live.loop.ticks, 20) << "the first snapshot comes after 20 ticks";
  EXPECT_EQ(live.activity, "idle");
  EXPECT_FALSE(live.realtime_priority) << "not asked for";
  EXPECT_EQ(fleet.slots[0]->status().loop.ticks, fleet.schedulers[0]->rounds());
}

}  // namespace
}  // namespace vvt::agent
