// Writes the seed corpus of the fuzz targets (tests/fuzz/corpus/<target>/) from real encoded
// messages: every agent and server message type, each UDP frame, request bodies the routes read
// and short experiment CSVs from the simulated bench. Deterministic: the same files every run.
//   usage: make_fuzz_corpus tests/fuzz/corpus

#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "vvt/api/agent_protocol.hpp"
#include "vvt/api/bench_udp.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/api/experiment_csv.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/control/pi_controller.hpp"
#include "vvt/sim/experiment_runner.hpp"

namespace fs = std::filesystem;
namespace aa = vvt::api::agent;
namespace udp = vvt::api::udp;
using nlohmann::json;

namespace {

fs::path g_root;

void write(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = g_root / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

void write(const std::string& target, const std::string& name,
           const std::vector<std::uint8_t>& bytes) {
  write(target, name, std::string(bytes.begin(), bytes.end()));
}

vvt::sim::ExperimentPlan prbs_plan() {
  vvt::sim::ExperimentPlan plan;
  vvt::sim::PrbsIdPlan p;
  p.prbs_order = 9;
  p.settle_s = 0.5;
  plan.kind = p;
  return plan;
}

vvt::sim::ExperimentPlan step_plan() {
  vvt::sim::ExperimentPlan plan;
  vvt::sim::StepTestPlan s;
  s.controller = vvt::control::pi_controller(0.2, 0.1, 0.005);
  s.steps_deg = {0, 20, 0};
  s.hold_s = 1.0;
  plan.kind = s;
  return plan;
}

vvt::sim::ExperimentPlan open_loop_plan() {
  vvt::sim::ExperimentPlan plan;
  plan.kind = vvt::sim::OpenLoopPlan{{0.0, 5.0}, {0.1}, 0.3};
  return plan;
}

void agent_messages() {
  const std::string t = "agent_message";
  aa::Hello hello;
  hello.bench = "bench-1500";
  hello.driver = "sim";
  hello.capabilities = {"prbs_id", "step_test", "open_loop", "set_operating_point"};
  hello.last_acked_seq = 41;
  write(t, "hello.json", aa::encode(aa::AgentMessage{hello}));
  aa::Samples s;
  s.seq = 42;
  s.experiment_id = 3;
  s.first_tick = 20;
  s.r = {14, 26, 2, 26, 2, 2, 26, 26, 2, 14};
  s.u = {2.5, 3.7, 1.3, 3.6, 1.2, 1.3, 3.8, 3.7, 1.2, 2.5};
  s.y_time = {0.1021459907, 0.1222928073};
  s.y = {13, 14};
  write(t, "samples.json", aa::encode(aa::AgentMessage{s}));
  aa::Status st;
  st.activity = "experiment";
  st.experiment_id = 3;
  st.progress = 0.25;
  st.controller = "experiment";
  st.loop = {12000, 2, 48.0, 310.5, 21.2, 95.0};
  st.unacked_batches = 4;
  write(t, "status.json", aa::encode(aa::AgentMessage{st}));
  write(t, "fault.json",
        aa::encode(aa::AgentMessage{aa::Fault{43, "measurement_stale", 4012, 3, 0}}));
  aa::ExperimentDone done{44, 3, "complete", "", 1022, 256, aa::SampleChecksum{}.hex()};
  write(t, "experiment_done.json", aa::encode(aa::AgentMessage{done}));
  write(t, "controller_ack.json",
        aa::encode(aa::AgentMessage{aa::ControllerAck{7, 7, false, "sample time 0.01 s"}}));
  aa::Telemetry live;
  live.t0_s = 12.345;
  live.r = {14, 14, 14};
  live.u = {2.5, 2.51, 2.49};
  live.y = {13, std::numeric_limits<double>::quiet_NaN(), 14};
  write(t, "telemetry_idle.json", aa::encode(aa::AgentMessage{live}));
  live.experiment_id = 3;
  live.first_tick = 100;
  write(t, "telemetry_record.json", aa::encode(aa::AgentMessage{live}));
  write(t, "error.json",
        aa::encode(aa::AgentMessage{aa::Error{"operating_point_refused", "no", std::nullopt}}));

  write(t, "welcome.json", aa::encode(aa::ServerMessage{aa::Welcome{1, 41, 1.0}}));
  write(t, "ack.json", aa::encode(aa::ServerMessage{aa::Ack{42, true}}));
  write(t, "start_prbs.json",
        aa::encode(aa::ServerMessage{aa::StartExperiment{3, prbs_plan(), 7}}));
  write(t, "start_step.json",
        aa::encode(aa::ServerMessage{aa::StartExperiment{4, step_plan(), 1}}));
  write(t, "start_open_loop.json",
        aa::encode(aa::ServerMessage{aa::StartExperiment{5, open_loop_plan(), 1}}));
  write(t, "stop.json", aa::encode(aa::ServerMessage{aa::Stop{3}}));
  write(t, "deploy.json",
        aa::encode(aa::ServerMessage{
            aa::DeployController{7, 7, vvt::control::pi_controller(0.2, 0.1, 0.005)}}));
  write(t, "set_operating_point.json",
        aa::encode(aa::ServerMessage{aa::SetOperatingPoint{{1800, 55, 80}}}));
  write(t, "server_error.json",
        aa::encode(aa::ServerMessage{aa::Error{"seq_gap", "seq: expected 5, got 7", 7}}));
}

void udp_frames() {
  const std::string t = "udp_frame";
  write(t, "command", udp::encode(udp::CommandFrame{17, 16, 3.25}));
  udp::MeasurementFrame m;
  m.seq = 18;
  m.tick = 16;
  m.time_s = 0.085;
  write(t, "measurement_none", udp::encode(m));
  m.events = {{0.0821, 13.0}};
  write(t, "measurement_one", udp::encode(m));
  m.status = udp::MeasurementFrame::command_late | udp::MeasurementFrame::sensor_fault;
  m.events.clear();
  for (std::size_t i = 0; i < udp::kMaxEvents; ++i) m.events.emplace_back(0.08 + 1e-4 * i, 13.0);
  write(t, "measurement_full", udp::encode(m));
  write(t, "restart", udp::encode(udp::RestartFrame{1, 11, 1200, 50, 90}));
}

std::string csv_of(const vvt::sim::ExperimentPlan& plan, double rpm) {
  vvt::sim::SimulationSetup setup;
  setup.operating_point.rpm = rpm;
  const auto result = vvt::sim::run_experiment(plan, setup);
  vvt::api::ExperimentMetadata meta;
  meta.rpm = rpm;
  meta.kp = 0.1;
  meta.bench = "sim";
  meta.other["plan"] = std::string(vvt::sim::plan_name(plan));
  std::ostringstream out;
  vvt::api::write_experiment_csv(out, meta, result.record, !result.measurements_on_grid);
  return out.str();
}

void experiment_csvs() {
  const std::string t = "experiment_csv";
  auto short_prbs = prbs_plan();
  short_prbs.duration_s = 0.3;
  write(t, "prbs_off_grid.csv", csv_of(short_prbs, 1300));
  write(t, "open_loop.csv", csv_of(open_loop_plan(), 1500));
  write(t, "on_grid.csv",
        "# input_period_s: 0.005\n# kp: 0.1\n# rpm: 1500\nt,r,u,y\n0,14,2.5,14\n0.005,26,1.6,\n"
        "0.01,2,3.4,\n0.015,26,1.6,\n0.02,2,3.5,13\n0.025,26,1.7,\n0.03,2,3.3,\n");
}

void json_bodies() {
  const std::string t = "json_body";
  write(t, "start_prbs.json", json{{"plan", aa::plan_to_json(prbs_plan())}, {"seed", 7}}.dump());
  write(t, "start_step.json",
        json{{"plan", aa::plan_to_json(step_plan())}, {"name", "step"}}.dump());
  write(t, "operating_point.json", aa::operating_point_to_json({1200, 50, 85}).dump());
  vvt::lti::StateSpace plant;
  plant.a = Eigen::Matrix2d{{0.0, 1.0}, {-20.67, -7.615}};
  plant.b = Eigen::Vector2d(0.0, 1.0);
  plant.c = Eigen::RowVector2d(647.2, -0.06);
  plant.d = Eigen::Matrix<double, 1, 1>::Zero();
  write(t, "model.json", json{{"name", "plant"}, {"model", vvt::api::model_to_json(plant)}}.dump());
  write(t, "controller.json",
        json{{"name", "pi"},
             {"controller",
              vvt::api::controller_to_json(vvt::control::pi_controller(0.2, 0.1, 0.005))}}
            .dump());
  write(t, "reader.json",
        json{{"name", "x"}, {"rpm", 1500}, {"seed", 3}, {"bench_id", 2}, {"r", {1, 20}}}.dump());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_fuzz_corpus tests/fuzz/corpus\n";
    return 2;
  }
  g_root = argv[1];
  agent_messages();
  udp_frames();
  experiment_csvs();
  json_bodies();
  return 0;
}
