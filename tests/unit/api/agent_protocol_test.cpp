// The agent protocol: every message survives encode -> decode, bad frames are refused naming the
// field, and the message types the code handles are the ones api/asyncapi.yaml documents.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <string>

#include "test_paths.hpp"
#include "vvt/api/agent_protocol.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/control/pi_controller.hpp"

namespace vvt::api::agent {
namespace {

TEST(AgentProtocol, SamplesRoundTripBitForBit) {
  Samples s;
  s.seq = 12;
  s.experiment_id = 3;
  s.first_tick = 40;
  s.r = {14.0, 0.1 + 0.2, -1e-300};
  s.u = {2.5, 3.141592653589793, 5.0};
  s.y_time = {0.0123456789012345678, 0.02};
  s.y = {13.0, 14.0};
  const auto back = std::get<Samples>(decode_agent_message(encode(AgentMessage{s})));
  EXPECT_EQ(back.seq, 12);
  EXPECT_EQ(back.first_tick, 40);
  EXPECT_EQ(back.r, s.r);  // exact: JSON numbers round-trip doubles
  EXPECT_EQ(back.u, s.u);
  EXPECT_EQ(back.y_time, s.y_time);
  EXPECT_EQ(sequence_number(AgentMessage{back}), 12);
}

TEST(AgentProtocol, TelemetryCarriesItsExperimentAndRecordIndex) {
  Telemetry t;
  t.t0_s = 1.25;
  t.r = {1, 2};
  t.u = {2.5, 2.6};
  t.y = {14.0, std::numeric_limits<double>::quiet_NaN()};
  t.experiment_id = 4;
  t.first_tick = 100;
  auto back = std::get<Telemetry>(decode_agent_message(encode(AgentMessage{t})));
  EXPECT_EQ(back.experiment_id, 4);
  EXPECT_EQ(back.first_tick, 100);
  EXPECT_TRUE(std::isnan(back.y[1]));
  // Frames merge only within one experiment phase, with the record indices following on.
  Telemetry next = t;
  next.t0_s = 1.26;
  next.first_tick = 102;
  EXPECT_TRUE(continues(t, next));
  next.first_tick = 103;
  EXPECT_FALSE(continues(t, next));
  next.first_tick.reset();
  EXPECT_FALSE(continues(t, next));  // settling after recording: another phase
  next.first_tick = 102;
  next.experiment_id = 5;
  EXPECT_FALSE(continues(t, next));
  next.experiment_id = 4;
  append(t, next);
  EXPECT_EQ(keep_last(t, 3), 1);
  EXPECT_EQ(t.first_tick, 101);
  // Idle ticks carry neither field on the wire.
  Telemetry idle;
  idle.r = idle.u = idle.y = {0.0};
  const std::string text = encode(AgentMessage{idle});
  EXPECT_EQ(text.find("experiment_id"), std::string::npos) << text;
  EXPECT_THROW(
      decode_agent_message(
          R"({"type":"telemetry","t0_s":0,"dt_s":0.005,"r":[],"u":[],"y":[],"first_tick":3})"),
      ProtocolError);  // a record index without its experiment
}

TEST(AgentProtocol, CommandsRoundTrip) {
  StartExperiment start;
  start.experiment_id = 5;
  sim::PrbsIdPlan p;
  p.prbs_order = 9;
  p.kp = 0.15;
  start.plan.kind = p;
  start.plan.u0 = 2.2;
  start.seed = 99;
  const auto back = std::get<StartExperiment>(decode_server_message(encode(ServerMessage{start})));
  EXPECT_EQ(back.seed, 99u);
  EXPECT_EQ(std::get<sim::PrbsIdPlan>(back.plan.kind).prbs_order, 9);
  EXPECT_DOUBLE_EQ(std::get<sim::PrbsIdPlan>(back.plan.kind).kp, 0.15);
  EXPECT_DOUBLE_EQ(back.plan.u0, 2.2);

  DeployController d{7, 7, control::pi_controller(0.2, 0.1, 0.005)};
  const auto dback = std::get<DeployController>(decode_server_message(encode(ServerMessage{d})));
  EXPECT_EQ(dback.version, 7);
  EXPECT_TRUE(dback.controller.discrete.a.isApprox(d.controller.discrete.a));
}

TEST(AgentProtocol, RefusesBadFramesNamingTheField) {
  auto code_of = [](const std::string& text) {
    try {
      decode_agent_message(text);
    } catch (const ProtocolError& e) {
      return e.code() + " " + e.what();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(code_of("{oops").rfind("malformed_json", 0), 0u);
  EXPECT_EQ(code_of("42").rfind("malformed_json", 0), 0u);
  EXPECT_EQ(code_of(R"({"type":"nope"})").rfind("unknown_type", 0), 0u);
  EXPECT_NE(code_of(R"({"type":"fault","seq":0,"reason":"x","tick":1,"controller_version":0})")
                .find("seq: must be >= 1"),
            std::string::npos);
  EXPECT_NE(
      code_of(R"({"type":"fault","seq":1,"reason":"x","tick":1,"controller_version":0,"z":1})")
          .find("z: unknown field"),
      std::string::npos);
  EXPECT_NE(
      code_of(
          R"({"type":"samples","seq":1,"experiment_id":1,"first_tick":0,"r":[],"u":[],"y_time":[],"y":[]})")
          .find("r: a batch holds at least one tick"),
      std::string::npos);
  EXPECT_THROW(decode_server_message(R"({"type":"start_experiment","experiment_id":1,"seed":1,)"
                                     R"("plan":{"kind":"prbs_id","prbs_order":"x"}})"),
               ProtocolError);
  EXPECT_THROW(plan_from_json(nlohmann::json{{"kind", "prbs_id"}, {"kq", 1}}), JsonError);
  EXPECT_THROW(operating_point_from_json(nlohmann::json{{"rpm", 100000}}), JsonError);
}

// Issue 14: a plan accepts only the PRBS orders the generator has taps for (6 .. 16; plans used to
// accept 2 .. 20 and fail when run), and the error names the field.
TEST(AgentProtocol, PrbsOrderOnlyWhereTheGeneratorHasTaps) {
  for (int order : {1, 2, 5, 17, 20, 30}) {
    try {
      plan_from_json(nlohmann::json{{"kind", "prbs_id"}, {"prbs_order", order}}, "plan");
      ADD_FAILURE() << "order " << order << " accepted";
    } catch (const JsonError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("plan.prbs_order: ", 0), 0u) << e.what();
    }
  }
  for (int order : {6, 11, 13, 16}) {
    const auto plan =
        plan_from_json(nlohmann::json{{"kind", "prbs_id"}, {"prbs_order", order}}, "plan");
    EXPECT_EQ(std::get<sim::PrbsIdPlan>(plan.kind).prbs_order, order);
  }
}

TEST(AgentProtocol, ChecksumDoesNotDependOnBatching) {
  SampleChecksum whole, other;
  for (int k = 0; k < 100; ++k) whole.add_tick(0.1 * k, 2.5);
  for (int k = 0; k < 100; ++k) other.add_tick(0.1 * k, 2.5);
  EXPECT_EQ(whole.hex(), other.hex());
  other.add_measurement(0.0, 1.0);
  EXPECT_NE(whole.hex(), other.hex());
  SampleChecksum swapped;
  swapped.add_tick(2.5, 0.0);
  SampleChecksum straight;
  straight.add_tick(0.0, 2.5);
  EXPECT_NE(swapped.hex(), straight.hex());
}

// A single-server agent's status has no link fields (what servers before them accept); an agent
// with several replicas names the one it is on and its failovers, and both survive the decoder.
TEST(AgentProtocol, StatusCarriesTheServerReplicaOnlyWhenGiven) {
  Status plain;
  const std::string text = encode(AgentMessage{plain});
  EXPECT_EQ(text.find("server_url"), std::string::npos) << text;
  EXPECT_EQ(text.find("failovers"), std::string::npos) << text;
  const auto back = std::get<Status>(decode_agent_message(text));
  EXPECT_FALSE(back.server_url);
  EXPECT_FALSE(back.failovers);

  Status linked;
  linked.server_url = "ws://b:8080/api/v1/agents/connect";
  linked.failovers = 3;
  const auto again = std::get<Status>(decode_agent_message(encode(AgentMessage{linked})));
  EXPECT_EQ(again.server_url, linked.server_url);
  EXPECT_EQ(again.failovers, 3);

  auto j = nlohmann::json::parse(encode(AgentMessage{linked}));
  j["failovers"] = -1;
  EXPECT_THROW(decode_agent_message(j.dump()), ProtocolError);
  j["failovers"] = 1;
  j["server_url"] = 5;
  EXPECT_THROW(decode_agent_message(j.dump()), ProtocolError);
}

// The messages listed under each operation of api/asyncapi.yaml.
std::set<std::string> documented(const std::string& operation) {
  std::ifstream in(VVT_SOURCE_DIR + "/api/asyncapi.yaml");
  std::string line;
  std::set<std::string> out;
  bool inside = false;
  const std::regex ref(R"(#/channels/[a-z]+/messages/([a-z_]+))");
  while (std::getline(in, line)) {
    if (line == "  " + operation + ":") {
      inside = true;
      continue;
    }
    if (inside && line.size() > 2 && line[2] != ' ') break;  // the next operation
    std::smatch m;
    if (inside && std::regex_search(line, m, ref)) {
      std::string name = m[1];
      if (name.rfind("stream_", 0) == 0) name = name.substr(7);  // stream_telemetry, stream_error
      out.insert(name);
    }
  }
  return out;
}

TEST(AgentProtocol, AsyncApiListsExactlyTheMessageTypesTheCodeHandles) {
  std::set<std::string> agent, server;
  for (auto t : agent_message_types()) agent.emplace(t);
  for (auto t : server_message_types()) server.emplace(t);
  EXPECT_EQ(documented("agentSends"), agent);
  EXPECT_EQ(documented("serverSends"), server);
  EXPECT_EQ(agent.size(), 8u);
  std::set<std::string> client, fanout;
  for (auto t : stream_client_message_types()) client.emplace(t);
  for (auto t : stream_server_message_types()) fanout.emplace(t);
  EXPECT_EQ(documented("streamClientSends"), client);
  EXPECT_EQ(documented("streamServerSends"), fanout);
}

}  // namespace
}  // namespace vvt::api::agent
