// A blackholed link, as a pulled cable: the TCP connections through the proxy stay open but
// nothing passes, bytes nor closes. The agent must notice within its 2 s idle timeout (Beast's
// keep-alive pings), the server must mark the bench disconnected within its own 2 s (bounded here
// at 3 s with the status polling), the 5 ms loop must run on throughout, and once the cable is
// back the experiment that ran across the outage is stored complete, nothing lost or doubled.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "agent_fixture.hpp"
#include "vvt/sim/experiment_plan.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

class AgentLinkTest : public AgentFixture {};

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::int64_t loop_ticks(client::HttpClient& c, std::int64_t bench) {
  const json live = c.get("/api/v1/benches/" + std::to_string(bench)).json()["live"];
  if (!live["status"].is_object()) return -1;
  return live["status"]["loop"]["ticks"].get<std::int64_t>();
}

TEST_F(AgentLinkTest, ABlackholedLinkIsDetectedOnBothSidesAndLosesNothing) {
  auto c = server_->client();  // straight to the server, not through the proxy
  const Bench b = make_bench(c, "cable");
  TcpProxy proxy(server_->port());
  constexpr double kSpeed = 4.0;
  auto& agent = start_agent(b, "cable", proxy.port(), {"--accelerated", "4", "--seed", "5"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("cable");
  // 2 x 4095 ticks, 41 s of loop time: about 10 s at x4, longer than the outage below.
  auto r = c.post_json("/api/v1/benches/" + std::to_string(b.id) + "/experiments",
                       {{"plan", prbs_plan(12)}, {"seed", 2}});
  ASSERT_EQ(r.status, 201) << r.body;
  const auto id = r.json()["id"].get<std::int64_t>();
  std::int64_t ticks_before = -1;
  ASSERT_TRUE(wait_until([&] { return (ticks_before = loop_ticks(c, b.id)) > 0; }));
  const auto status_seen = Clock::now();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // samples flowing

  const std::size_t lost_before = count_of(agent_log("cable"), "link lost");
  proxy.blackhole();
  const auto pulled = Clock::now();
  double agent_s = -1.0, server_s = -1.0;
  while (seconds_since(pulled) < 10.0 && (agent_s < 0.0 || server_s < 0.0)) {
    if (agent_s < 0.0 && count_of(agent_log("cable"), "link lost") > lost_before) {
      agent_s = seconds_since(pulled);
    }
    if (server_s < 0.0 && !connected(c, b.id)) server_s = seconds_since(pulled);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::cout << "[ measured ] agent noticed the pulled cable after " << agent_s
            << " s, the server after " << server_s << " s\n";
  ASSERT_GE(agent_s, 0.0) << "the agent never noticed\n" << agent_log("cable");
  // 2 s of silence, plus the scheduling of a loaded machine and the 20 ms polling.
  EXPECT_LE(agent_s, 2.5) << agent_log("cable");
  EXPECT_GE(agent_s, 0.9) << "detected before any timeout could have run: not a blackhole";
  ASSERT_GE(server_s, 0.0) << "the server never marked the bench disconnected";
  EXPECT_LE(server_s, 3.0);
  // While the cable is out the agent's reconnects lead nowhere.
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_FALSE(connected(c, b.id));
  EXPECT_TRUE(agent.running());
  EXPECT_EQ(experiment(c, id)["status"], "running");

  proxy.restore();
  const auto restored = Clock::now();
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); }, std::chrono::seconds(15)))
      << agent_log("cable");
  std::cout << "[ measured ] reconnected " << seconds_since(restored)
            << " s after the cable returned\n";
  // The loop ran on: its tick count (in the first status after the reconnect) covers the outage.
  std::int64_t ticks_after = -1;
  ASSERT_TRUE(wait_until(
      [&] {
        ticks_after = loop_ticks(c, b.id);
        return ticks_after > ticks_before && seconds_since(restored) > 1.2;
      },
      std::chrono::seconds(15)));
  const double elapsed = seconds_since(status_seen);
  const double nominal = elapsed * kSpeed / 0.005;
  std::cout << "[ measured ] " << ticks_after - ticks_before << " loop ticks in " << elapsed
            << " s (nominal " << nominal << ")\n";
  EXPECT_GT(static_cast<double>(ticks_after - ticks_before), 0.5 * nominal);

  const json e = wait_finished(c, id, std::chrono::seconds(120));
  ASSERT_EQ(e["status"], "complete") << e.dump() << agent_log("cable");
  sim::ExperimentPlan plan;
  plan.kind = sim::PrbsIdPlan{0.1, 12, 12.0, 14.0, 1, 1, 1.0};
  std::int64_t ticks = 0, measurements = 0;
  EXPECT_EQ(exported_checksum(c, id, ticks, measurements), e["agent_checksum"]);
  EXPECT_EQ(ticks, sim::recorded_ticks(plan, 0.005));
  EXPECT_EQ(e["tick_count"].get<std::int64_t>(), ticks);
  EXPECT_EQ(measurements, e["measurement_count"].get<std::int64_t>());
  EXPECT_TRUE(agent.running());
  const std::string log = agent_log("cable");
  EXPECT_GE(count_of(log, "connected as bench"), 2u) << log;  // again through the proxy
}

}  // namespace
}  // namespace vvt::integration
