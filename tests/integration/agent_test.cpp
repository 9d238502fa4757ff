// Bench agents against the real server, as real processes over real WebSockets: commanded PRBS
// experiments streamed losslessly (sample count and checksum against the agent's own), link cuts
// and a server killed mid-experiment, the measurement-fault fallback stored as a fault, deploys
// refused by validation, and bad frames answered without storing anything.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "agent_fixture.hpp"
#include "vvt/api/agent_protocol.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/control/pi_controller.hpp"
#include "vvt/sim/experiment_plan.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

class AgentTest : public AgentFixture {};

TEST_F(AgentTest, ThreeAgentsStreamPrbsExperimentsExactlyOnceAndTheyIdentify) {
  auto c = server_->client();
  const std::vector<std::pair<std::string, std::string>> points = {
      {"1000", "45"}, {"1500", "60"}, {"1800", "60"}};
  std::vector<Bench> benches;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::string name = "bench-" + points[i].first;
    benches.push_back(make_bench(c, name));
    start_agent(benches.back(), name, server_->port(),
                {"--rpm", points[i].first, "--oil-psi", points[i].second, "--accelerated", "25",
                 "--seed", std::to_string(i + 1)});
  }
  for (const auto& b : benches) {
    ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("bench-1000");
  }
  std::vector<std::int64_t> experiments;
  for (const auto& b : benches) {
    auto r = c.post_json("/api/v1/benches/" + std::to_string(b.id) + "/experiments",
                         {{"plan", prbs_plan(10)}, {"name", "prbs"}, {"seed", 7}});
    ASSERT_EQ(r.status, 201) << r.body;
    EXPECT_EQ(r.json()["status"], "running");
    experiments.push_back(r.json()["id"].get<std::int64_t>());
  }
  // A second experiment on a busy bench is refused.
  auto busy = c.post_json("/api/v1/benches/" + std::to_string(benches[0].id) + "/experiments",
                          {{"plan", prbs_plan(8)}});
  EXPECT_EQ(busy.status, 409) << busy.body;

  sim::ExperimentPlan plan;
  plan.kind = sim::PrbsIdPlan{0.1, 10, 12.0, 14.0, 1, 1, 1.0};
  const long expected_ticks = sim::recorded_ticks(plan, 0.005);
  for (std::size_t i = 0; i < experiments.size(); ++i) {
    const json e = wait_finished(c, experiments[i], std::chrono::seconds(120));
    ASSERT_EQ(e["status"], "complete") << e.dump() << agent_log("bench-" + points[i].first);
    EXPECT_EQ(e["tick_count"].get<long>(), expected_ticks);
    std::int64_t ticks = 0, measurements = 0;
    const std::string sum = exported_checksum(c, experiments[i], ticks, measurements);
    EXPECT_EQ(sum, e["agent_checksum"]) << "stored samples differ from what the agent recorded";
    EXPECT_EQ(ticks, expected_ticks);
    EXPECT_EQ(measurements, e["measurement_count"].get<std::int64_t>());
    // 4 cam events per engine cycle: about rpm/30 per second of record.
    const double seconds = 0.005 * static_cast<double>(expected_ticks);
    const double rpm = std::stod(points[i].first);
    EXPECT_NEAR(static_cast<double>(measurements), seconds * rpm / 30.0, 3.0);
  }
  // The streamed experiment identifies like an imported one.
  auto job = c.post_json("/api/v1/jobs", {{"kind", "identify"},
                                          {"experiment_id", experiments[1]},
                                          {"params", {{"markov", 40}, {"order", 2}}}});
  ASSERT_EQ(job.status, 202) << job.body;
  const json done = wait_for_job(c, job.json()["id"]);
  ASSERT_EQ(done["status"], "succeeded") << done.dump();
  const auto model_id = done["result"]["model_id"].get<std::int64_t>();

  // The dual-input OCC (Eq. 31 weights) designed on that model is validated, deployed to the
  // bench and runs a step test there; the baseline PI runs the same test for the comparison.
  auto design = c.post_json("/api/v1/jobs", {{"kind", "design"},
                                             {"model_id", model_id},
                                             {"params",
                                              {{"variant", "dual_input"},
                                               {"wp", 1.0},
                                               {"v", 0.01},
                                               {"r", {1.0, 20.0}},
                                               {"ybar", 200.0}}}});
  ASSERT_EQ(design.status, 202) << design.body;
  const json designed = wait_for_job(c, design.json()["id"]);
  ASSERT_EQ(designed["status"], "succeeded") << designed.dump();
  const auto occ = designed["result"]["controller_id"].get<std::int64_t>();
  auto deploy = c.post_json("/api/v1/controllers/" + std::to_string(occ) + "/deploy",
                            {{"bench_id", benches[1].id}});
  ASSERT_EQ(deploy.status, 201) << deploy.body;
  const auto deployment = deploy.json()["id"].get<std::int64_t>();
  ASSERT_TRUE(wait_until([&] {
    return c.get("/api/v1/deployments/" + std::to_string(deployment)).json()["status"] == "active";
  }));
  const json step_plan = {
      {"kind", "step_test"}, {"steps_deg", {0, 20, 0}}, {"hold_s", 1.5}, {"settle_s", 0.5}};
  auto step = c.post_json("/api/v1/benches/" + std::to_string(benches[1].id) + "/experiments",
                          {{"plan", step_plan}, {"name", "step occ"}});  // the deployed OCC
  ASSERT_EQ(step.status, 201) << step.body;
  const json occ_step = wait_finished(c, step.json()["id"], std::chrono::seconds(120));
  EXPECT_EQ(occ_step["status"], "complete") << occ_step.dump();
  EXPECT_EQ(occ_step["tick_count"].get<long>(), 900);
  json pi_plan = step_plan;
  pi_plan["controller"] = api::controller_to_json(control::pi_controller(0.2, 0.1, 0.005));
  auto pi_step = c.post_json("/api/v1/benches/" + std::to_string(benches[1].id) + "/experiments",
                             {{"plan", pi_plan}, {"name", "step pi"}});
  ASSERT_EQ(pi_step.status, 201) << pi_step.body;
  EXPECT_EQ(wait_finished(c, pi_step.json()["id"], std::chrono::seconds(120))["status"],
            "complete");
  // The bench reports its loop (the status is sent every second: wait for one after the end).
  json live;
  EXPECT_TRUE(wait_until([&] {
    live = c.get("/api/v1/benches/" + std::to_string(benches[1].id)).json()["live"];
    return live["status"].is_object() && live["status"]["activity"] == "idle";
  })) << live.dump();
  EXPECT_GT(live["status"]["loop"]["ticks"].get<long>(), expected_ticks);
  EXPECT_GE(live["status"]["loop"]["jitter_max_us"].get<double>(),
            live["status"]["loop"]["jitter_p99_us"].get<double>());
}

TEST_F(AgentTest, LinkCutsAndAServerKillLoseAndDuplicateNothing) {
  auto c = server_->client();
  const Bench b = make_bench(c, "flaky");
  TcpProxy proxy(server_->port());
  auto& agent = start_agent(b, "flaky", proxy.port(), {"--accelerated", "10", "--seed", "3"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("flaky");
  auto r = c.post_json("/api/v1/benches/" + std::to_string(b.id) + "/experiments",
                       {{"plan", prbs_plan(11)}});  // 20.5 s of record: ~2 s at x10
  ASSERT_EQ(r.status, 201) << r.body;
  const auto id = r.json()["id"].get<std::int64_t>();
  std::mt19937 random(42);
  std::uniform_int_distribution<int> pause_ms(40, 250);
  for (int cut = 0; cut < 10; ++cut) {
    std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms(random)));
    proxy.cut();
  }
  // The server dies mid-run and comes back on another port; the agent keeps its loop running.
  server_->kill_now();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(agent.running());
  server_ = std::make_unique<ServerProcess>(db_);
  proxy.retarget(server_->port());
  proxy.cut();
  auto c2 = server_->client();
  const json e = wait_finished(c2, id, std::chrono::seconds(120));
  ASSERT_EQ(e["status"], "complete") << e.dump() << agent_log("flaky");
  std::int64_t ticks = 0, measurements = 0;
  EXPECT_EQ(exported_checksum(c2, id, ticks, measurements), e["agent_checksum"]);
  EXPECT_EQ(ticks, 2 * 2047);
  EXPECT_TRUE(agent.running());
  const std::string log = agent_log("flaky");
  EXPECT_NE(log.find("link lost"), std::string::npos) << log;
}

TEST_F(AgentTest, NonFiniteMeasurementFallsBackToPiAndTheFaultIsStored) {
  auto c = server_->client();
  const Bench b = make_bench(c, "dead-sensor");
  // The sensor reads NaN from 2 s of simulated time on.
  start_agent(b, "dead-sensor", server_->port(),
              {"--accelerated", "10", "--inject-fault", "sensor_nan@2"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("dead-sensor");
  json faults;
  ASSERT_TRUE(wait_until([&] {
    faults = c.get("/api/v1/benches/" + std::to_string(b.id) + "/faults").json()["items"];
    return !faults.empty();
  })) << agent_log("dead-sensor");
  EXPECT_EQ(faults[0]["reason"], "measurement_non_finite");
  // Within one tick of the first NaN (cam events at 1500 rpm every 4 ticks, from 2 s on).
  EXPECT_GE(faults[0]["tick"].get<long>(), 400);
  EXPECT_LE(faults[0]["tick"].get<long>(), 406);
  const json live = c.get("/api/v1/benches/" + std::to_string(b.id)).json()["live"];
  EXPECT_EQ(live["last_fault"]["reason"], "measurement_non_finite");
}

TEST_F(AgentTest, StaleMeasurementFallsBackAndFailsTheRunningExperiment) {
  auto c = server_->client();
  const Bench b = make_bench(c, "silent-sensor");
  start_agent(b, "silent-sensor", server_->port(),
              {"--accelerated", "10", "--inject-fault", "sensor_stale@3"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("silent-sensor");
  auto r = c.post_json("/api/v1/benches/" + std::to_string(b.id) + "/experiments",
                       {{"plan", prbs_plan(10)}});
  ASSERT_EQ(r.status, 201) << r.body;
  const json e = wait_finished(c, r.json()["id"].get<std::int64_t>(), std::chrono::seconds(60));
  EXPECT_EQ(e["status"], "failed") << e.dump();
  EXPECT_NE(e["error"].get<std::string>().find("measurement_stale"), std::string::npos);
  const json faults = c.get("/api/v1/benches/" + std::to_string(b.id) + "/faults").json()["items"];
  ASSERT_FALSE(faults.empty());
  // The experiment's controller fell back, and so did the bench controller after it (the sensor
  // stays silent).
  bool during_experiment = false;
  for (const auto& f : faults) {
    EXPECT_EQ(f["reason"], "measurement_stale") << f.dump();
    during_experiment = during_experiment || f["experiment_id"] == r.json()["id"];
  }
  EXPECT_TRUE(during_experiment) << faults.dump();
}

TEST_F(AgentTest, DeployIsValidatedOnTheModelsAndRefusalsNeverReachTheAgent) {
  auto c = server_->client();
  const Bench b = make_bench(c, "deploy");
  start_agent(b, "deploy", server_->port(), {"--accelerated", "5"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("deploy");
  // A plant in the paper's range: 40 deg/V, a pole at -8 rad/s (continuous).
  const json plant = {{"domain", "continuous"}, {"ts", 0},        {"a", {{-8.0}}},
                      {"b", {{1.0}}},           {"c", {{320.0}}}, {"d", {{0.0}}}};
  auto model = c.post_json("/api/v1/models", {{"name", "plant 1500"}, {"model", plant}});
  ASSERT_EQ(model.status, 201) << model.body;
  const auto model_id = model.json()["id"].get<std::int64_t>();
  auto family = c.post_json("/api/v1/families", {{"name", "deploy family"}});
  ASSERT_EQ(family.status, 201) << family.body;
  const auto family_id = family.json()["id"].get<std::int64_t>();
  auto added = c.post_json("/api/v1/families/" + std::to_string(family_id) + "/models",
                           {{"model_id", model_id}});
  ASSERT_TRUE(added.ok()) << added.body;
  auto controller = [&](const std::string& name, double kp, double ki, bool with_model) {
    json body = api::controller_to_json(control::pi_controller(kp, ki, 0.005));
    json request = {{"name", name}, {"controller", body}};
    if (with_model) request["model_id"] = model_id;
    auto r = c.post_json("/api/v1/controllers", request);
    if (r.status != 201) throw std::runtime_error(r.body);
    return r.json()["id"].get<std::int64_t>();
  };
  // 20 V/deg: the server stores it only without a model (it checks a controller against its
  // model), and the deploy, validated on the family, refuses it.
  const auto wild = controller("wild", 20.0, 0.0, false);
  auto refused = c.post_json("/api/v1/controllers/" + std::to_string(wild) + "/deploy",
                             {{"bench_id", b.id}, {"family_id", family_id}});
  ASSERT_EQ(refused.status, 422) << refused.body;
  EXPECT_NE(refused.json()["detail"].get<std::string>().find("model " + std::to_string(model_id)),
            std::string::npos)
      << refused.body;
  EXPECT_FALSE(refused.json()["validation"]["passed"].get<bool>());
  EXPECT_EQ(c.get("/api/v1/deployments").json()["total"], 0);

  // Without a family or a model there is nothing to validate on: refused too.
  auto no_models =
      c.post_json("/api/v1/controllers/" + std::to_string(wild) + "/deploy", {{"bench_id", b.id}});
  EXPECT_EQ(no_models.status, 422) << no_models.body;
  const auto pi = controller("pi", 0.02, 0.01, true);  // validated on its model's family
  auto deployed =
      c.post_json("/api/v1/controllers/" + std::to_string(pi) + "/deploy", {{"bench_id", b.id}});
  ASSERT_EQ(deployed.status, 201) << deployed.body;
  const auto deployment = deployed.json()["id"].get<std::int64_t>();
  json d;
  ASSERT_TRUE(wait_until([&] {
    d = c.get("/api/v1/deployments/" + std::to_string(deployment)).json();
    return d["status"] != "pending";
  }));
  EXPECT_EQ(d["status"], "active") << d.dump();
  EXPECT_GE(d["history"].size(), 2u);
  ASSERT_TRUE(wait_until([&] {
    const json live = c.get("/api/v1/benches/" + std::to_string(b.id)).json()["live"];
    return live["status"].is_object() && live["status"]["controller_version"] == deployment;
  }));
  // A clean stop with an agent connected (its session must not outlive the server's I/O).
  EXPECT_EQ(server_->terminate(), 0);
}

// The udp driver against the reference target gives the same experiment as the sim driver with
// the same seed, bit for bit (both restart the simulated phaser at the seeded start).
TEST_F(AgentTest, UdpDriverAgainstTheBenchPeerMatchesTheSimDriverBitForBit) {
  auto c = server_->client();
  // The peer prints its port on its first line.
  int out[2];
  ASSERT_EQ(pipe(out), 0);
  const pid_t peer = fork();
  if (peer == 0) {
    dup2(out[1], STDOUT_FILENO);
    close(out[0]);
    std::string path = VVT_BENCH_PEER_PATH;
    execl(path.c_str(), path.c_str(), "--port", "0", "--rpm", "1200", "--oil-psi", "50",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  close(out[1]);
  std::string line;
  char ch = 0;
  while (read(out[0], &ch, 1) == 1 && ch != '\n') line += ch;
  const auto colon = line.rfind(':');
  ASSERT_NE(colon, std::string::npos) << line;
  const std::string peer_port = line.substr(colon + 1);
  const Bench udp = make_bench(c, "udp-bench");
  const Bench sim = make_bench(c, "sim-bench");
  start_agent(udp, "udp-bench", server_->port(),
              {"--driver", "udp", "--udp-target", "127.0.0.1:" + peer_port, "--rpm", "1200",
               "--oil-psi", "50", "--accelerated", "5", "--udp-timeout-ms", "200"});
  start_agent(sim, "sim-bench", server_->port(),
              {"--rpm", "1200", "--oil-psi", "50", "--accelerated", "5"});
  ASSERT_TRUE(wait_until([&] { return connected(c, udp.id) && connected(c, sim.id); }))
      << agent_log("udp-bench");
  std::vector<std::int64_t> ids;
  for (const auto& b : {udp, sim}) {
    auto r = c.post_json("/api/v1/benches/" + std::to_string(b.id) + "/experiments",
                         {{"plan", prbs_plan(9)}, {"seed", 11}});
    ASSERT_EQ(r.status, 201) << r.body;
    ids.push_back(r.json()["id"].get<std::int64_t>());
  }
  const json a = wait_finished(c, ids[0], std::chrono::seconds(120));
  const json b = wait_finished(c, ids[1], std::chrono::seconds(120));
  ::kill(peer, SIGKILL);
  waitpid(peer, nullptr, 0);
  close(out[0]);
  ASSERT_EQ(a["status"], "complete") << a.dump() << agent_log("udp-bench");
  ASSERT_EQ(b["status"], "complete") << b.dump();
  EXPECT_EQ(a["tick_count"], b["tick_count"]);
  EXPECT_EQ(a["measurement_count"], b["measurement_count"]);
  EXPECT_EQ(a["agent_checksum"], b["agent_checksum"]);  // every sample, bit for bit
}

TEST_F(AgentTest, StreamDeliversLiveTelemetryWithASingleUseTicket) {
  auto c = server_->client();
  const Bench b = make_bench(c, "live");
  start_agent(b, "live", server_->port(), {"--accelerated", "2"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("live");
  auto t = c.post_json("/api/v1/stream/tickets", json::object());
  ASSERT_EQ(t.status, 201) << t.body;
  const std::string target = t.json()["url"];
  RawAgentSocket ws(server_->port(), "", target);
  ws.send_text(json{{"type", "subscribe"}, {"benches", {b.id}}}.dump());
  const json first = ws.receive_type("telemetry");
  ASSERT_EQ(first.value("bench_id", 0), b.id) << first.dump();
  ASSERT_FALSE(first["r"].empty());
  EXPECT_EQ(first["r"].size(), first["y"].size());
  const json second = ws.receive_type("telemetry");
  EXPECT_GT(second["t0_s"].get<double>(), first["t0_s"].get<double>());  // the plot advances
  ws.send_text(R"({"type":"subscribe","benches":["x"]})");
  EXPECT_EQ(ws.receive_type("error").value("code", ""), "invalid_field");
  // The ticket was used: a second connection with it is refused.
  RawAgentSocket again(server_->port(), "", target);
  EXPECT_EQ(again.receive_type("__close__").value("closed", 0), 4001);
}

// A list of benches needs their status, not their samples: telemetry false sends bench_status
// only, and subscribing again with telemetry turns the samples on.
TEST_F(AgentTest, AStatusOnlySubscriptionGetsStatusAndNoTelemetry) {
  auto c = server_->client();
  const Bench b = make_bench(c, "status-only");
  start_agent(b, "status-only", server_->port(), {"--accelerated", "2"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("status-only");
  auto t = c.post_json("/api/v1/stream/tickets", json::object());
  ASSERT_EQ(t.status, 201) << t.body;
  RawAgentSocket ws(server_->port(), "", t.json()["url"].get<std::string>());
  ws.send_text(json{{"type", "subscribe"}, {"benches", {b.id}}, {"telemetry", false}}.dump());
  int statuses = 0, telemetry = 0;
  while (statuses < 3) {  // about 3 s, while the agent streams telemetry at 10 frames/s
    const json frame = ws.receive();
    ASSERT_FALSE(frame.contains("closed")) << frame.dump();
    if (frame.value("type", "") == "bench_status") {
      EXPECT_EQ(frame.value("bench_id", 0), b.id) << frame.dump();
      EXPECT_TRUE(frame["live"].value("connected", false)) << frame.dump();
      ++statuses;
    }
    if (frame.value("type", "") == "telemetry") ++telemetry;
  }
  EXPECT_EQ(telemetry, 0);
  ws.send_text(json{{"type", "subscribe"}, {"benches", {b.id}}, {"telemetry", true}}.dump());
  EXPECT_EQ(ws.receive_type("telemetry").value("bench_id", 0), b.id);
  ws.send_text(R"({"type":"unsubscribe","benches":[1],"telemetry":false})");
  EXPECT_EQ(ws.receive_type("error").value("code", ""), "invalid_field");
}

// Each bad frame gets an answer (an error message, a close code or both) and stores nothing.
TEST_F(AgentTest, BadFramesAreAnsweredAndStoreNothing) {
  auto c = server_->client();
  const Bench b = make_bench(c, "raw");
  const Bench other = make_bench(c, "other");
  auto counts = [&] {
    auto e = c.get("/api/v1/experiments").json()["total"].get<long>();
    auto f = c.get("/api/v1/benches/" + std::to_string(b.id) + "/faults").json()["items"].size();
    return std::to_string(e) + "/" + std::to_string(f);
  };
  const std::string before = counts();
  const json hello = {{"type", "hello"},
                      {"bench", "raw"},
                      {"protocol_version", 1},
                      {"driver", "sim"},
                      {"capabilities", json::array()},
                      {"operating_point", {{"rpm", 1500}, {"oil_psi", 60}, {"oil_temp_c", 90}}},
                      {"period_s", 0.005},
                      {"last_acked_seq", 0}};
  int cases = 0;
  auto expect_closed = [&](RawAgentSocket& ws, int code) {
    const json j = ws.receive_type("__close__");
    EXPECT_EQ(j.value("closed", 0), code) << j.dump();
    ++cases;
  };
  auto expect_error = [&](RawAgentSocket& ws, const std::string& code) {
    const json j = ws.receive_type("error");
    EXPECT_EQ(j.value("code", ""), code) << j.dump();
    ++cases;
  };
  auto welcomed = [&]() {
    auto ws = std::make_unique<RawAgentSocket>(server_->port(), b.token);
    ws->send_text(hello.dump());
    const json w = ws->receive_type("welcome");
    EXPECT_EQ(w.value("type", ""), "welcome") << w.dump();
    return ws;
  };

  {  // 1 wrong token
    RawAgentSocket ws(server_->port(), "vvt_not-a-token");
    expect_closed(ws, 4001);
  }
  {  // 2 no token at all
    RawAgentSocket ws(server_->port(), "");
    expect_closed(ws, 4001);
  }
  {  // 3 another bench's name in hello
    RawAgentSocket ws(server_->port(), other.token);
    ws.send_text(hello.dump());
    expect_error(ws, "bench_mismatch");
    expect_closed(ws, 4004);
  }
  {  // 4 unsupported protocol version
    RawAgentSocket ws(server_->port(), b.token);
    json h = hello;
    h["protocol_version"] = 9;
    ws.send_text(h.dump());
    expect_error(ws, "version_unsupported");
    expect_closed(ws, 4005);
  }
  {  // 5 something else before hello
    RawAgentSocket ws(server_->port(), b.token);
    ws.send_text(R"({"type":"status"})");
    expect_error(ws, "invalid_field");
    expect_closed(ws, 1008);
  }
  {  // 6 malformed JSON before hello
    RawAgentSocket ws(server_->port(), b.token);
    ws.send_text("{not json");
    expect_error(ws, "malformed_json");
    expect_closed(ws, 1008);
  }
  {  // 7 hello never sent within 5 s
    RawAgentSocket ws(server_->port(), b.token);
    expect_closed(ws, 4002);
  }
  {  // 8 binary frame
    auto ws = welcomed();
    ws->send_binary(std::string("\x01\x02\x03", 3));
    expect_error(*ws, "binary_frame");
    expect_closed(*ws, 1003);
  }
  {  // 9 oversize frame (Beast answers 1009)
    auto ws = welcomed();
    ws->send_text(std::string((1 << 20) + 100, ' '));
    expect_closed(*ws, 1009);
  }
  {
    auto ws = welcomed();
    // 10 malformed JSON, 11 not an object, 12 unknown type, 13 missing field, 14 unknown field,
    // 15 a number out of range (JSON has no infinity: the parser refuses it), 16 u shorter than r,
    // 17 decreasing measurement times.
    const std::vector<std::pair<std::string, std::string>> frames = {
        {"{\"type\":", "malformed_json"},
        {"[1,2,3]", "malformed_json"},
        {R"({"type":"launch_rocket"})", "unknown_type"},
        {R"({"type":"samples","seq":1})", "invalid_field"},
        {R"({"type":"fault","seq":1,"reason":"x","tick":1,"controller_version":0,"extra":1})",
         "invalid_field"},
        {R"({"type":"samples","seq":1,"experiment_id":1,"first_tick":0,"r":[1e999],"u":[1],"y_time":[],"y":[]})",
         "malformed_json"},
        {R"({"type":"samples","seq":1,"experiment_id":1,"first_tick":0,"r":[1,2],"u":[1],"y_time":[],"y":[]})",
         "invalid_field"},
        {R"({"type":"samples","seq":1,"experiment_id":1,"first_tick":0,"r":[1],"u":[1],"y_time":[0.2,0.1],"y":[1,2]})",
         "invalid_field"},
    };
    for (const auto& [frame, code] : frames) {
      ws->send_text(frame);
      expect_error(*ws, code);
    }
    // 18 samples for an experiment that is not running (consumed, acknowledged, not stored)
    ws->send_text(
        R"({"type":"samples","seq":1,"experiment_id":99,"first_tick":0,"r":[1],"u":[1],"y_time":[],"y":[]})");
    expect_error(*ws, "not_running");
    EXPECT_EQ(ws->receive_type("ack").value("seq", 0), 1);  // consumed: the agent moves on
    // 19 a replayed seq: acknowledged as a duplicate, nothing applied
    ws->send_text(
        R"({"type":"samples","seq":1,"experiment_id":99,"first_tick":0,"r":[1],"u":[1],"y_time":[],"y":[]})");
    const json dup = ws->receive_type("ack");
    EXPECT_TRUE(dup.value("duplicate", false)) << dup.dump();
    ++cases;
    // 20 a gap in seq
    ws->send_text(
        R"({"type":"fault","seq":7,"reason":"measurement_stale","tick":1,"controller_version":0})");
    expect_error(*ws, "seq_gap");
    // 21 hello twice
    ws->send_text(hello.dump());
    expect_error(*ws, "hello_twice");
    expect_closed(*ws, 1008);
  }
  {  // 22 a flood beyond the rate limit
    auto ws = welcomed();
    json status = {{"type", "status"},
                   {"activity", "idle"},
                   {"progress", 0},
                   {"controller", "baseline"},
                   {"controller_version", 0},
                   {"operating_point", hello["operating_point"]},
                   {"loop",
                    {{"ticks", 0},
                     {"overruns", 0},
                     {"jitter_p99_us", 0},
                     {"jitter_max_us", 0},
                     {"exec_mean_us", 0},
                     {"exec_max_us", 0}}},
                   {"unacked_batches", 0}};
    const std::string text = status.dump();
    for (int i = 0; i < 1000; ++i) ws->send_text(text);
    expect_error(*ws, "rate_limited");
    expect_closed(*ws, 4008);
  }
  {  // 23 a second connection of the same bench replaces the first
    auto first = welcomed();
    auto second = welcomed();
    expect_closed(*first, 4003);
  }
  EXPECT_GE(cases, 20);
  EXPECT_EQ(counts(), before);  // no experiment, no fault
}

}  // namespace
}  // namespace vvt::integration
