// AgentRepository's behaviour on both backends: the sequenced appends (each seq applied once, in
// order, also when two connections apply it at once), experiment ends checked against the
// agent's checksum, faults and deployments.

#include <gtest/gtest.h>

#include <atomic>
#include <string>
#include <thread>
#include <vector>

#include "repository_set.hpp"

namespace vvt::server {
namespace {

namespace aa = api::agent;
using Kind = ApplyOutcome::Kind;

aa::Samples samples(std::int64_t seq, std::int64_t experiment, std::int64_t first_tick, int n) {
  aa::Samples s;
  s.seq = seq;
  s.experiment_id = experiment;
  s.first_tick = first_tick;
  for (int k = 0; k < n; ++k) {
    const double t = static_cast<double>(first_tick + k);
    s.r.push_back(t / 7.0);
    s.u.push_back(-t / 3.0);
    if (k % 2 == 0) {
      s.y_time.push_back(0.005 * t + 0.001);
      s.y.push_back(t / 11.0);
    }
  }
  return s;
}

class AgentRepositoryTest : public RepositoryTest {
 protected:
  void SetUp() override {
    RepositoryTest::SetUp();
    if (IsSkipped()) return;
    NewBench b;
    b.name = "cell";
    b.agent_token_hash = "agent-hash";
    bench_ = all().benches.create(b).value().id;
  }
  std::optional<std::int64_t> start_experiment() {
    NewBenchExperiment e;
    e.bench_id = bench_;
    e.kind = "prbs";
    e.name = "commanded";
    e.kp = 0.1;
    e.metadata = nlohmann::json::object();
    e.config = {{"seed", 1}};
    return all().agents.create_bench_experiment(e);
  }
  ApplyOutcome apply(const aa::AgentMessage& m) { return all().agents.apply(bench_, m); }
  std::int64_t bench_ = 0;
};

TEST_P(AgentRepositoryTest, EachSequenceNumberIsAppliedOnceAndInOrder) {
  const auto exp = start_experiment();
  ASSERT_TRUE(exp);
  EXPECT_FALSE(start_experiment()) << "two experiments running on one bench";
  EXPECT_EQ(all().agents.running_experiment(bench_), exp);
  EXPECT_EQ(apply(samples(1, *exp, 0, 10)).kind, Kind::applied);
  EXPECT_EQ(apply(samples(1, *exp, 0, 10)).kind, Kind::duplicate);
  const auto gap = apply(samples(3, *exp, 10, 10));
  EXPECT_EQ(gap.kind, Kind::gap);
  EXPECT_EQ(gap.expected_seq, 2);
  EXPECT_EQ(all().agents.last_seq(bench_), 1);
  // A first_tick that does not continue the record is rejected, and consumed.
  const auto wrong = apply(samples(2, *exp, 5, 10));
  EXPECT_EQ(wrong.kind, Kind::rejected);
  EXPECT_EQ(wrong.code, "invalid_field");
  EXPECT_NE(wrong.reason.find("first_tick"), std::string::npos) << wrong.reason;
  EXPECT_EQ(all().agents.last_seq(bench_), 2);
  EXPECT_EQ(apply(samples(3, *exp, 10, 10)).kind, Kind::applied);
  const auto e = all().experiments.get(*exp);
  EXPECT_EQ(e->tick_count, 20);
  EXPECT_EQ(e->measurement_count, 10);
  EXPECT_EQ(e->status, "running");
  EXPECT_EQ(all().agents.bench(bench_)->last_seq, 3);
  // Samples for an experiment that is not running here.
  const auto stray = apply(samples(4, *exp + 100, 0, 1));
  EXPECT_EQ(stray.kind, Kind::rejected);
  EXPECT_EQ(stray.code, "not_running");
}

TEST_P(AgentRepositoryTest, TheSameMessageFromTwoConnectionsAtOnceIsAppliedOnce) {
  const auto exp = start_experiment();
  ASSERT_TRUE(exp);
  for (std::int64_t seq = 1; seq <= 10; ++seq) {
    std::atomic<int> applied{0}, duplicate{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 3; ++t) {
      threads.emplace_back([&] {
        const auto out = apply(samples(seq, *exp, (seq - 1) * 4, 4));
        if (out.kind == Kind::applied) ++applied;
        if (out.kind == Kind::duplicate) ++duplicate;
      });
    }
    for (auto& th : threads) th.join();
    EXPECT_EQ(applied.load(), 1) << "seq " << seq;
    EXPECT_EQ(duplicate.load(), 2) << "seq " << seq;
  }
  EXPECT_EQ(all().experiments.get(*exp)->tick_count, 40);
  EXPECT_EQ(all().experiments.load(*exp)->record.r.size(), 40);
}

TEST_P(AgentRepositoryTest, AnExperimentEndsCompleteOnlyWhenTheStoredSamplesMatchTheAgents) {
  const auto exp = start_experiment();
  ASSERT_TRUE(exp);
  aa::SampleChecksum checksum;
  std::int64_t measurements = 0;
  for (std::int64_t seq = 1; seq <= 3; ++seq) {
    const auto s = samples(seq, *exp, (seq - 1) * 50, 50);
    for (size_t k = 0; k < s.r.size(); ++k) checksum.add_tick(s.r[k], s.u[k]);
    for (size_t k = 0; k < s.y.size(); ++k) checksum.add_measurement(s.y_time[k], s.y[k]);
    measurements += static_cast<std::int64_t>(s.y.size());
    ASSERT_EQ(apply(s).kind, Kind::applied);
  }
  aa::ExperimentDone done;
  done.seq = 4;
  done.experiment_id = *exp;
  done.status = "complete";
  done.tick_count = 150;
  done.measurement_count = measurements;
  done.checksum = checksum.hex();
  const auto out = apply(done);
  EXPECT_EQ(out.kind, Kind::applied);
  EXPECT_EQ(out.experiment_status, "complete");
  const auto e = all().experiments.get(*exp);
  EXPECT_EQ(e->status, "complete");
  EXPECT_EQ(e->agent_checksum, checksum.hex());
  EXPECT_FALSE(e->error);
  EXPECT_TRUE(e->finished_at);
  EXPECT_FALSE(all().agents.running_experiment(bench_));

  // A second experiment whose end claims samples that were never stored.
  const auto other = start_experiment();
  ASSERT_TRUE(other);
  ASSERT_EQ(apply(samples(5, *other, 0, 20)).kind, Kind::applied);
  done.seq = 6;
  done.experiment_id = *other;
  done.tick_count = 21;
  const auto differs = apply(done);
  EXPECT_EQ(differs.experiment_status, "failed");
  const auto failed = all().experiments.get(*other);
  EXPECT_EQ(failed->status, "failed");
  ASSERT_TRUE(failed->error);
  EXPECT_NE(failed->error->find("stored samples differ"), std::string::npos) << *failed->error;
  // Ending it again: it no longer runs.
  done.seq = 7;
  EXPECT_EQ(apply(done).code, "not_running");
}

TEST_P(AgentRepositoryTest, AFaultPutsTheActiveDeploymentInFallbackAndFaultsListNewestFirst) {
  NewController k;
  k.name = "pi";
  k.kind = "pi";
  k.body = nlohmann::json::object();
  const auto controller = all().controllers.insert(k);
  const auto first = all().agents.create_deployment(controller, bench_, {{"ok", true}});
  const auto pending = all().agents.deployment(first);
  ASSERT_TRUE(pending);
  EXPECT_EQ(pending->at("status"), "pending");
  EXPECT_EQ(pending->at("validation"), (nlohmann::json{{"ok", true}}));
  EXPECT_EQ(pending->at("history").size(), 1u);
  EXPECT_FALSE(all().agents.active_deployment(bench_));
  all().agents.deployment_status(first, "active", "acknowledged");
  EXPECT_EQ(all().agents.active_deployment(bench_), first);
  const auto second = all().agents.create_deployment(controller, bench_, {});
  all().agents.deployment_status(second, "active", "acknowledged");
  EXPECT_EQ(all().agents.deployment(first)->at("status"), "replaced");
  EXPECT_EQ(all().agents.active_deployment(bench_), second);
  all().agents.deployment_status(second + 100, "active", "nothing");  // no such deployment

  aa::Fault f;
  f.seq = 1;
  f.reason = "phase_error";
  f.tick = 1234;
  f.controller_version = second;
  EXPECT_EQ(apply(f).kind, Kind::applied);
  f.seq = 2;
  f.reason = "overrun";
  f.controller_version = 0;
  f.experiment_id = 999;  // not this bench's: stored without it
  EXPECT_EQ(apply(f).kind, Kind::applied);
  const auto fallback = all().agents.deployment(second);
  EXPECT_EQ(fallback->at("status"), "fallback");
  const auto& history = fallback->at("history");
  ASSERT_EQ(history.size(), 3u) << history.dump();
  EXPECT_EQ(history[2].at("status"), "fallback");
  EXPECT_EQ(history[2].at("detail"), "phase_error");
  EXPECT_EQ(all().agents.active_deployment(bench_), second) << "a fallback is still deployed";

  const auto faults = all().agents.faults(bench_, 1, 0);
  EXPECT_EQ(faults.at("total"), 2);
  ASSERT_EQ(faults.at("items").size(), 1u);
  EXPECT_EQ(faults.at("items")[0].at("reason"), "overrun");
  EXPECT_TRUE(faults.at("items")[0].at("experiment_id").is_null());
  EXPECT_EQ(all().agents.faults(bench_, 1, 1).at("items")[0].at("tick"), 1234);

  const auto list = all().agents.deployments(bench_, 10, 0);
  EXPECT_EQ(list.at("total"), 2);
  EXPECT_EQ(list.at("items")[0].at("id"), second);
  EXPECT_EQ(all().agents.deployments(bench_ + 100, 10, 0).at("total"), 0);
  EXPECT_EQ(all().agents.deployments(std::nullopt, 10, 0).at("total"), 2);
}

TEST_P(AgentRepositoryTest, IdentityTouchAndFailingACommandedExperiment) {
  const auto identity = all().agents.bench_by_token_hash("agent-hash");
  ASSERT_TRUE(identity);
  EXPECT_EQ(identity->id, bench_);
  EXPECT_EQ(identity->driver, "sim");
  EXPECT_EQ(identity->last_seq, 0);
  EXPECT_FALSE(all().agents.bench(bench_ + 100));
  all().agents.touch(bench_, "online");
  const auto b = all().benches.get(bench_);
  EXPECT_EQ(b->status, "online");
  EXPECT_TRUE(b->last_seen_at);
  const auto exp = start_experiment();
  ASSERT_TRUE(exp);
  all().agents.fail_experiment(*exp, "the agent is gone");
  const auto e = all().experiments.get(*exp);
  EXPECT_EQ(e->status, "failed");
  EXPECT_EQ(e->error, "the agent is gone");
  EXPECT_TRUE(start_experiment()) << "a failed experiment still blocks the bench";
  EXPECT_ANY_THROW(all().agents.apply(bench_ + 100, samples(1, *exp, 0, 1)));
}

INSTANTIATE_TEST_SUITE_P(Backends, AgentRepositoryTest,
                         ::testing::Values(Backend::sqlite, Backend::postgresql), backend_name);

}  // namespace
}  // namespace vvt::server
