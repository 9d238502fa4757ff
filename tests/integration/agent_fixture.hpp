#pragma once
// What the agent tests share: a server per test with its temporary folder, real agent processes
// with their logs, and REST helpers for benches, experiments and their stored samples.

#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "agent_process.hpp"
#include "vvt/api/agent_protocol.hpp"

namespace vvt::integration {

struct Bench {
  std::int64_t id = 0;
  std::string token;
};

inline Bench make_bench(client::HttpClient& c, const std::string& name,
                        const std::string& driver = "sim") {
  auto r = c.post_json("/api/v1/benches", {{"name", name}, {"driver", driver}});
  if (r.status != 201) throw std::runtime_error("bench not created: " + r.body);
  return {r.json()["id"].get<std::int64_t>(), r.json()["agent_token"].get<std::string>()};
}

inline bool connected(client::HttpClient& c, std::int64_t bench) {
  auto r = c.get("/api/v1/benches/" + std::to_string(bench));
  return r.status == 200 && r.json()["live"]["connected"].get<bool>();
}

inline nlohmann::json experiment(client::HttpClient& c, std::int64_t id) {
  return c.get("/api/v1/experiments/" + std::to_string(id)).json();
}

inline nlohmann::json wait_finished(client::HttpClient& c, std::int64_t id,
                                    std::chrono::seconds timeout) {
  nlohmann::json e;
  wait_until(
      [&] {
        e = experiment(c, id);
        return e["status"] != "running";
      },
      timeout);
  return e;
}

// The checksum of the samples as the server exports them, computed here independently.
inline std::string exported_checksum(client::HttpClient& c, std::int64_t id, std::int64_t& ticks,
                                     std::int64_t& measurements) {
  const nlohmann::json s = c.get("/api/v1/experiments/" + std::to_string(id) + "/samples").json();
  api::agent::SampleChecksum sum;
  for (std::size_t k = 0; k < s["r"].size(); ++k) sum.add_tick(s["r"][k], s["u"][k]);
  for (std::size_t k = 0; k < s["y"].size(); ++k) sum.add_measurement(s["y_time"][k], s["y"][k]);
  ticks = static_cast<std::int64_t>(s["r"].size());
  measurements = static_cast<std::int64_t>(s["y"].size());
  return sum.hex();
}

inline nlohmann::json prbs_plan(int order, int periods = 1, double settle_s = 1.0) {
  return {{"kind", "prbs_id"}, {"kp", 0.1},          {"prbs_order", order}, {"amplitude_deg", 12},
          {"nominal_deg", 14}, {"periods", periods}, {"settle_s", settle_s}};
}

class AgentFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir();
    db_ = (dir_ / "vvt.db").string();
    server_ = std::make_unique<ServerProcess>(db_);
  }
  void TearDown() override {
    agents_.clear();
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::string ws_url(int port) const { return "ws://127.0.0.1:" + std::to_string(port); }
  AgentProcess& start_agent(const Bench& b, const std::string& name, int port,
                            std::vector<std::string> extra) {
    agents_.push_back(
        std::make_unique<AgentProcess>(ws_url(port), b.token, name, extra, dir_ / (name + ".log")));
    return *agents_.back();
  }
  std::string agent_log(const std::string& name) const {
    std::ifstream in(dir_ / (name + ".log"));
    return std::string(std::istreambuf_iterator<char>(in), {});
  }

  std::filesystem::path dir_;
  std::string db_;
  std::unique_ptr<ServerProcess> server_;
  std::vector<std::unique_ptr<AgentProcess>> agents_;
};

}  // namespace vvt::integration
