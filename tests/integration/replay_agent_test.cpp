// The replay driver end to end: a recording that vvtctl simulate wrote is played by a real
// `vvt-agent --driver replay`, an experiment commanded over REST is streamed to the real server,
// and the server stores exactly the file's measurements (count, times and values, bit for bit);
// an experiment longer than the file stops at its end, named as such.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "agent_fixture.hpp"
#include "vvt/api/experiment_csv.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

class ReplayAgentTest : public AgentFixture {
 protected:
  // A closed-loop PRBS recording of the simulated phaser, recorded from its first tick on.
  std::string record(const std::string& name) {
    const std::string path = (dir_ / name).string();
    const auto [code, out] =
        run_command(std::string(VVTCTL_PATH) +
                    " simulate --plan prbs_id --kp 0.1 --prbs-order 9 --amplitude 12 --nominal 14"
                    " --settle 0 --rpm 1200 --oil-psi 50 --seed 21 > " +
                    path);
    if (code != 0) throw std::runtime_error("vvtctl simulate failed");
    return path;
  }
};

TEST_F(ReplayAgentTest, ACommandedExperimentStoresExactlyTheFilesMeasurements) {
  auto c = server_->client();
  const std::string csv = record("recording.csv");
  const auto file = api::read_experiment_csv_file(csv);
  ASSERT_GT(file.record.y.size(), 100);
  ASSERT_FALSE(api::measurements_on_grid(file.record));  // with y_t: times off the tick grid
  const Bench b = make_bench(c, "replayed", "replay");
  start_agent(b, "replayed", server_->port(),
              {"--driver", "replay", "--replay", csv, "--accelerated", "5"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("replayed");
  const json bench = c.get("/api/v1/benches/" + std::to_string(b.id)).json();
  EXPECT_EQ(bench["live"]["driver"], "replay") << bench.dump();

  // The file's own plan, from its first row (no settling).
  auto r = c.post_json("/api/v1/benches/" + std::to_string(b.id) + "/experiments",
                       {{"plan", prbs_plan(9, 1, 0.0)}, {"name", "replayed"}});
  ASSERT_EQ(r.status, 201) << r.body;
  const auto id = r.json()["id"].get<std::int64_t>();
  const json e = wait_finished(c, id, std::chrono::seconds(120));
  ASSERT_EQ(e["status"], "complete") << e.dump() << agent_log("replayed");
  EXPECT_EQ(e["tick_count"].get<Eigen::Index>(), file.record.r.size());
  EXPECT_EQ(e["measurement_count"].get<Eigen::Index>(), file.record.y.size());
  std::int64_t ticks = 0, measurements = 0;
  EXPECT_EQ(exported_checksum(c, id, ticks, measurements), e["agent_checksum"]);

  const json s = c.get("/api/v1/experiments/" + std::to_string(id) + "/samples").json();
  ASSERT_EQ(s["y"].size(), static_cast<std::size_t>(file.record.y.size()));
  for (Eigen::Index j = 0; j < file.record.y.size(); ++j) {
    const auto i = static_cast<std::size_t>(j);
    ASSERT_EQ(s["y_time"][i].get<double>(), file.record.y_time(j)) << "measurement " << j;
    ASSERT_EQ(s["y"][i].get<double>(), file.record.y(j)) << "measurement " << j;
  }
  // Fed the same measurements, the agent's loop recomputes the recorded reference and commands.
  ASSERT_EQ(s["u"].size(), static_cast<std::size_t>(file.record.u.size()));
  for (Eigen::Index k = 0; k < file.record.u.size(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    ASSERT_EQ(s["r"][i].get<double>(), file.record.r(k)) << "tick " << k;
    ASSERT_NEAR(s["u"][i].get<double>(), file.record.u(k), 1e-8) << "tick " << k;
  }

  // Longer than the recording: stopped at its end, with every row and the reason stored.
  json longer = prbs_plan(9, 1, 0.0);
  longer["duration_s"] = 0.005 * static_cast<double>(file.record.r.size()) + 3.0;
  auto r2 = c.post_json("/api/v1/benches/" + std::to_string(b.id) + "/experiments",
                        {{"plan", longer}, {"name", "too long"}});
  ASSERT_EQ(r2.status, 201) << r2.body;
  const json e2 = wait_finished(c, r2.json()["id"].get<std::int64_t>(), std::chrono::seconds(120));
  EXPECT_EQ(e2["status"], "stopped") << e2.dump();
  EXPECT_NE(e2.value("error", "").find("replay"), std::string::npos) << e2.dump();
  EXPECT_EQ(e2["tick_count"].get<Eigen::Index>(), file.record.r.size());
  EXPECT_EQ(e2["measurement_count"].get<Eigen::Index>(), file.record.y.size());
  // Past the end the silent bench falls back and says so (a fault, not a made-up measurement);
  // while the file played nothing tripped the guard.
  json faults;
  EXPECT_TRUE(wait_until([&] {
    faults = c.get("/api/v1/benches/" + std::to_string(b.id) + "/faults").json()["items"];
    return !faults.empty();
  })) << agent_log("replayed");
  for (const auto& f : faults) {
    EXPECT_EQ(f["reason"], "measurement_stale") << f.dump();
    EXPECT_TRUE(f["experiment_id"].is_null()) << f.dump();
  }
}

// --inject-fault reaches a replay bench too (it was applied to the sim driver alone): the file's
// measurements read NaN from 1 s on, and the agent falls back to the PI and reports it.
TEST_F(ReplayAgentTest, AnInjectedSensorFaultFallsBackOnAReplayBench) {
  auto c = server_->client();
  const std::string csv = record("faulty.csv");
  const Bench b = make_bench(c, "replay-fault", "replay");
  start_agent(b, "replay-fault", server_->port(),
              {"--driver", "replay", "--replay", csv, "--replay-loop", "--accelerated", "5",
               "--inject-fault", "sensor_nan@1"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("replay-fault");
  json faults;
  ASSERT_TRUE(wait_until([&] {
    faults = c.get("/api/v1/benches/" + std::to_string(b.id) + "/faults").json()["items"];
    return !faults.empty();
  })) << agent_log("replay-fault");
  EXPECT_EQ(faults[0]["reason"], "measurement_non_finite") << faults.dump();
  EXPECT_GE(faults[0]["tick"].get<long>(), 200);  // not before 1 s
}

}  // namespace
}  // namespace vvt::integration
