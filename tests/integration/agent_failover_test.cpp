// An agent given several server replicas (--server A,B,...): it skips dead replicas at once
// (one refused connect each, no backoff per replica), and when its server dies it reconnects to
// the next within a bound, shows up there with its bench, and its control loop (a deployed PI)
// ticks on throughout. The replicas here are real vvt-server processes with separate SQLite files;
// B starts from a copy of A's file, as replicas sharing PostgreSQL will see the same bench, token
// and applied seq. Also: a bad --server entry ends the real binary with exit code 2, naming it.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include "agent_fixture.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/control/pi_controller.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;
using FailoverClock = std::chrono::steady_clock;

double seconds_after(FailoverClock::time_point t) {
  return std::chrono::duration<double>(FailoverClock::now() - t).count();
}

// A loopback port nothing listens on (bound, then released): connects to it are refused.
int refused_port() {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor a(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  return a.local_endpoint().port();
}

std::string agent_url(int port) {
  std::string url = "ws://127.0.0.1:";
  url += std::to_string(port);
  return url;
}

// A consistent snapshot of a live server's database file (VACUUM INTO reads one transaction).
void snapshot_database(const std::string& from, const std::string& to) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(from.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  sqlite3_busy_timeout(db, 10000);
  char* error = nullptr;
  const std::string sql = "VACUUM INTO '" + to + "'";
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string message = error ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << message;
}

json live_of(client::HttpClient& c, std::int64_t bench) {
  auto r = c.get("/api/v1/benches/" + std::to_string(bench));
  return r.status == 200 ? r.json()["live"] : json();
}

class AgentFailoverTest : public AgentFixture {
 protected:
  void TearDown() override {
    agents_.clear();
    replica_b_.reset();
    AgentFixture::TearDown();
  }
  AgentProcess& start_agent_on(const Bench& b, const std::string& name, const std::string& servers,
                               std::vector<std::string> extra) {
    agents_.push_back(
        std::make_unique<AgentProcess>(servers, b.token, name, extra, dir_ / (name + ".log")));
    return *agents_.back();
  }
  std::unique_ptr<ServerProcess> replica_b_;
};

TEST_F(AgentFailoverTest, DeadReplicasAreSkippedWithoutABackoffEach) {
  auto c = server_->client();
  const Bench b = make_bench(c, "skipper");
  // Four dead replicas before the live one: a backoff per replica (0.2 + 0.4 + 0.8 + 1.6 s, at
  // least 2.25 s with the jitter) would be well above the bound; one pass costs four refusals.
  std::vector<int> dead;
  std::string servers;
  for (int i = 0; i < 4; ++i) {
    dead.push_back(refused_port());
    servers += agent_url(dead.back()) + ",";
  }
  servers += agent_url(server_->port());
  const auto started = FailoverClock::now();
  start_agent_on(b, "skipper", servers, {});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); }, std::chrono::seconds(20)))
      << agent_log("skipper");
  const double took = seconds_after(started);
  std::cout << "[ measured ] connected past 4 dead replicas " << took
            << " s after the agent started\n";
  // The wall time includes the agent process's start, which a loaded machine stretches (over the
  // former 1.5 s bound beside a parallel build); the delays the agent logged are the exact check.
  EXPECT_LT(took, 5.0) << agent_log("skipper");
  // Each switch is logged with the URL it goes to, in the list's order, and without a wait: a
  // backoff per replica would log 200, 400, 800 ms (jittered).
  const std::string log = agent_log("skipper");
  std::size_t at = 0;
  auto switched_at_once = [&](const std::string& url) {
    const auto next = log.find("switching to " + url + "/", at);
    if (next == std::string::npos) return false;
    at = next;
    const auto line_end = log.find('\n', next);
    return log.substr(next, line_end - next).find(" in 0 ms") != std::string::npos;
  };
  for (std::size_t i = 1; i < dead.size(); ++i) {
    EXPECT_TRUE(switched_at_once(agent_url(dead[i]))) << "switch to dead replica " << i << "\n"
                                                      << log;
  }
  EXPECT_TRUE(switched_at_once(agent_url(server_->port()))) << log;
  // The agent logs its welcome just after the server shows the bench connected: wait for it.
  const std::string welcome = "connected as bench " + std::to_string(b.id) + " to " +
                              agent_url(server_->port()) + "/api/v1/agents/connect";
  EXPECT_TRUE(wait_until([&] { return agent_log("skipper").find(welcome) != std::string::npos; },
                         std::chrono::seconds(10)))
      << agent_log("skipper");
  // The status names the replica it reached; reaching the first one is no failover.
  json live;
  ASSERT_TRUE(wait_until([&] {
    live = live_of(c, b.id);
    return live["status"].is_object();
  }));
  EXPECT_EQ(live["status"]["server_url"], agent_url(server_->port()) + "/api/v1/agents/connect");
  EXPECT_EQ(live["status"]["failovers"], 0);
}

// Replica B is reached through a proxy, so that it can be in the agent's list from the start and
// still begin from A's storage as A leaves it: A is frozen (SIGSTOP: it stores and acknowledges
// nothing more), its file copied, B started on the copy, then A is killed. B's storage is then
// what a shared database would hold when A died, and the agent must resend exactly the rest.
TEST_F(AgentFailoverTest, AKilledReplicaFailsOverToTheNextAndTheControllerRunsOn) {
  auto a = server_->client();
  const Bench b = make_bench(a, "replicated");
  TcpProxy proxy_b(refused_port());  // B is not up yet: its connects fail
  const std::string url_a = agent_url(server_->port()) + "/api/v1/agents/connect";
  const std::string url_b = agent_url(proxy_b.port()) + "/api/v1/agents/connect";
  constexpr double kSpeed = 2.0;
  auto& agent =
      start_agent_on(b, "replicated", url_a + "," + url_b, {"--accelerated", "2", "--seed", "9"});
  ASSERT_TRUE(wait_until([&] { return connected(a, b.id); })) << agent_log("replicated");

  // The bench runs a deployed PI (validated on its model's family).
  const json plant = {{"domain", "continuous"}, {"ts", 0},        {"a", {{-8.0}}},
                      {"b", {{1.0}}},           {"c", {{320.0}}}, {"d", {{0.0}}}};
  auto model = a.post_json("/api/v1/models", {{"name", "plant"}, {"model", plant}});
  ASSERT_EQ(model.status, 201) << model.body;
  auto family = a.post_json("/api/v1/families", {{"name", "failover family"}});
  ASSERT_EQ(family.status, 201) << family.body;
  ASSERT_TRUE(a.post_json("/api/v1/families/" +
                              std::to_string(family.json()["id"].get<std::int64_t>()) + "/models",
                          {{"model_id", model.json()["id"]}})
                  .ok());
  auto controller = a.post_json(
      "/api/v1/controllers",
      {{"name", "pi"},
       {"controller", api::controller_to_json(control::pi_controller(0.02, 0.01, 0.005))},
       {"model_id", model.json()["id"]}});
  ASSERT_EQ(controller.status, 201) << controller.body;
  auto deployed =
      a.post_json("/api/v1/controllers/" +
                      std::to_string(controller.json()["id"].get<std::int64_t>()) + "/deploy",
                  {{"bench_id", b.id}});
  ASSERT_EQ(deployed.status, 201) << deployed.body;
  const auto deployment = deployed.json()["id"].get<std::int64_t>();
  ASSERT_TRUE(wait_until([&] {
    const json live = live_of(a, b.id);
    return live["status"].is_object() && live["status"]["controller"] == "deployed" &&
           live["status"]["controller_version"] == deployment;
  })) << agent_log("replicated");

  // An experiment that runs across the failover: 2 x 2047 ticks, 21.5 s of loop time (~11 s).
  auto r = a.post_json("/api/v1/benches/" + std::to_string(b.id) + "/experiments",
                       {{"plan", prbs_plan(11)}, {"seed", 4}});
  ASSERT_EQ(r.status, 201) << r.body;
  const auto id = r.json()["id"].get<std::int64_t>();
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));  // samples stored on A
  json before;
  ASSERT_TRUE(wait_until([&] {
    before = live_of(a, b.id);
    return before["status"].is_object() && before["status"]["activity"] == "experiment";
  }));
  const auto ticks_before = before["status"]["loop"]["ticks"].get<std::int64_t>();
  const auto status_seen = FailoverClock::now();

  ASSERT_EQ(::kill(server_->pid(), SIGSTOP), 0);
  const std::string db_b = (dir_ / "replica-b.db").string();
  snapshot_database(db_, db_b);
  replica_b_ = std::make_unique<ServerProcess>(db_b);
  proxy_b.retarget(replica_b_->port());
  server_->kill_now();
  const auto killed = FailoverClock::now();
  const double frozen_s = std::chrono::duration<double>(killed - status_seen).count();

  auto c = replica_b_->client();
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); }, std::chrono::seconds(20)))
      << agent_log("replicated");
  const double failover_s = seconds_after(killed);
  std::cout << "[ measured ] A frozen for " << frozen_s << " s; the agent was on B " << failover_s
            << " s after A was killed\n";
  EXPECT_LT(failover_s, 3.0) << agent_log("replicated");
  EXPECT_TRUE(agent.running());

  // The bench is on B's list, connected, and its status says where it is.
  const json listed = c.get("/api/v1/benches").json()["items"];
  bool on_b = false;
  for (const auto& item : listed) {
    on_b = on_b || (item["id"] == b.id && item["live"]["connected"] == true);
  }
  EXPECT_TRUE(on_b) << listed.dump();
  json after;
  ASSERT_TRUE(wait_until([&] {
    after = live_of(c, b.id);
    return after["status"].is_object();
  })) << agent_log("replicated");
  EXPECT_EQ(after["status"]["server_url"], url_b) << after.dump();
  EXPECT_EQ(after["status"]["failovers"], 1) << after.dump();

  // The loop never stopped: its tick count covers the freeze and the failover. (A status is up
  // to a second old: a window of a few seconds keeps that small against the nominal count.)
  const auto reconnected = FailoverClock::now();
  std::int64_t ticks_after = -1;
  ASSERT_TRUE(wait_until(
      [&] {
        ticks_after = live_of(c, b.id)["status"]["loop"]["ticks"].get<std::int64_t>();
        return seconds_after(reconnected) > 2.0;
      },
      std::chrono::seconds(15)));
  const double elapsed = seconds_after(status_seen);
  const double nominal = elapsed * kSpeed / 0.005;
  std::cout << "[ measured ] " << ticks_after - ticks_before << " loop ticks in " << elapsed
            << " s across the failover (nominal " << nominal << ")\n";
  EXPECT_GT(static_cast<double>(ticks_after - ticks_before), 0.5 * nominal);

  // B resumed after what A had stored, and the experiment ends complete there, nothing lost or
  // doubled: the resend followed B's welcome.
  const json e = wait_finished(c, id, std::chrono::seconds(120));
  ASSERT_EQ(e["status"], "complete") << e.dump() << agent_log("replicated");
  std::int64_t ticks = 0, measurements = 0;
  EXPECT_EQ(exported_checksum(c, id, ticks, measurements), e["agent_checksum"]);
  EXPECT_EQ(ticks, 2 * 2047);
  EXPECT_EQ(measurements, e["measurement_count"].get<std::int64_t>());
  const std::string log = agent_log("replicated");
  const auto welcome_b = log.find("to " + url_b + ", resuming after seq ");
  ASSERT_NE(welcome_b, std::string::npos) << log;
  EXPECT_NE(log.find("switching to " + url_b), std::string::npos) << log;
  // Samples had been stored on A before the freeze: B resumes after them, not from 0.
  EXPECT_EQ(log.find("resuming after seq 0 ", welcome_b), std::string::npos) << log;

  // Back from the experiment the bench runs the deployed PI again, not a fallback.
  ASSERT_TRUE(wait_until([&] {
    after = live_of(c, b.id);
    return after["status"].is_object() && after["status"]["activity"] == "idle";
  })) << after.dump();
  EXPECT_EQ(after["status"]["controller"], "deployed") << after.dump();
  EXPECT_EQ(after["status"]["controller_version"], deployment);
  EXPECT_TRUE(agent.running());
}

TEST_F(AgentFailoverTest, ABadServerEntryEndsTheAgentWithUsageExitCode) {
  ChildProcess agent({VVT_AGENT_PATH, "--server", "ws://127.0.0.1:1,,ws://127.0.0.1:2", "--token",
                      "t", "--bench", "b"},
                     dir_ / "bad.log");
  EXPECT_EQ(agent.wait(std::chrono::seconds(30)), 2);
  EXPECT_NE(agent_log("bad").find("--server: entry 2 of 'ws://127.0.0.1:1,,ws://127.0.0.1:2' is "
                                  "empty"),
            std::string::npos)
      << agent_log("bad");
  ChildProcess malformed({VVT_AGENT_PATH, "--server", "ws://127.0.0.1:1", "--server", "127.0.0.1:2",
                          "--token", "t", "--bench", "b"},
                         dir_ / "malformed.log");
  EXPECT_EQ(malformed.wait(std::chrono::seconds(30)), 2);
  EXPECT_NE(agent_log("malformed").find("--server: entry 2 '127.0.0.1:2' must start with ws://"),
            std::string::npos)
      << agent_log("malformed");
}

}  // namespace
}  // namespace vvt::integration
