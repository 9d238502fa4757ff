// The paper's campaign through real benches: a server, three simulated agents and `vvtctl
// campaign` as real processes. The campaign is killed after its identification and resumed; it
// must not redo finished experiments, and its report must trace every Table 3 number to the
// experiment, deployment and controller it came from. The metrics are checked against the stored
// samples, computed here independently.

#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "agent_process.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

constexpr double kHold = 3.0;

// vvtctl against the test server, as a child process that the test can kill.
ChildProcess vvtctl(std::vector<std::string> args, const std::string& url,
                    const std::filesystem::path& log) {
  args.insert(args.begin(), VVTCTL_PATH);
  return ChildProcess(std::move(args), log, {{"VVT_SERVER", url}, {"VVT_TOKEN", kAdminToken}});
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

json all_experiments(client::HttpClient& c) {
  return c.get("/api/v1/experiments?limit=1000").json()["items"];
}

class CampaignTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir();
    server_ = std::make_unique<ServerProcess>((dir_ / "vvt.db").string());
  }
  void TearDown() override {
    agents_.clear();
    server_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
  std::unique_ptr<ServerProcess> server_;
  std::vector<std::unique_ptr<AgentProcess>> agents_;
};

TEST_F(CampaignTest, RunsOnTheBenchesResumesAfterAKillAndTracesEveryNumber) {
  auto c = server_->client();
  const std::vector<std::string> rpms = {"1000", "1500", "1800"};
  for (std::size_t i = 0; i < rpms.size(); ++i) {
    const std::string name = "bench-" + rpms[i];
    auto r = c.post_json("/api/v1/benches", {{"name", name}, {"driver", "sim"}});
    ASSERT_EQ(r.status, 201) << r.body;
    agents_.push_back(std::make_unique<AgentProcess>(
        "ws://127.0.0.1:" + std::to_string(server_->port()), r.json()["agent_token"], name,
        std::vector<std::string>{"--rpm", rpms[i], "--accelerated", "10", "--seed",
                                 std::to_string(i + 1)},
        dir_ / (name + ".log")));
  }
  ASSERT_TRUE(wait_until([&] {
    int n = 0;
    const json benches = c.get("/api/v1/benches").json();
    for (const auto& b : benches["items"]) n += b["live"]["connected"] == true;
    return n == 3;
  }));

  // The first run is killed once the designs are done (identification finished).
  const std::vector<std::string> first = {
      "campaign", "--name", "test campaign", "--points", "1500:60,900:45", "--hold", "3"};
  json campaign;
  {
    ChildProcess run = vvtctl(first, server_->url(), dir_ / "first.log");
    ASSERT_TRUE(wait_until(
        [&] {
          const json list = c.get("/api/v1/campaigns").json();
          if (list["items"].empty()) return false;
          campaign = c.get("/api/v1/campaigns/" + list["items"][0]["id"].dump()).json();
          return campaign["steps"].contains("design:dual_input") || !run.running();
        },
        std::chrono::seconds(240)))
        << read_file(dir_ / "first.log");
    ASSERT_TRUE(campaign["steps"].contains("design:dual_input")) << read_file(dir_ / "first.log");
    run.kill_now();
  }
  const auto id = campaign["id"].get<std::int64_t>();
  std::size_t prbs_before = 0;
  for (const auto& e : all_experiments(c)) prbs_before += e["kind"] == "prbs";
  EXPECT_EQ(prbs_before, 2u);

  const auto report_dir = dir_ / "report";
  ChildProcess resumed =
      vvtctl({"campaign", "--resume", std::to_string(id), "--report", report_dir.string()},
             server_->url(), dir_ / "resumed.log");
  ASSERT_EQ(resumed.wait(std::chrono::seconds(400)), 0) << read_file(dir_ / "resumed.log");
  const std::string resumed_log = read_file(dir_ / "resumed.log");
  EXPECT_NE(resumed_log.find("identify 1500 rpm 60 psi: done before"), std::string::npos)
      << resumed_log;

  // Nothing finished was redone: still two identification experiments, and one step test per
  // operating point and controller.
  std::size_t prbs = 0, steps = 0;
  for (const auto& e : all_experiments(c)) {
    prbs += e["kind"] == "prbs";
    if (e["kind"] == "step") {
      ++steps;
      EXPECT_EQ(e["status"], "complete") << e.dump();
    }
  }
  EXPECT_EQ(prbs, 2u);
  EXPECT_EQ(steps, 4u);

  campaign = c.get("/api/v1/campaigns/" + std::to_string(id)).json();
  for (const char* key :
       {"family", "identify:1000:45", "identify:1500:60", "nominal", "design:pi", "design:single",
        "design:integrator", "design:dual_input", "validate:pi", "validate:dual_input",
        "step:1500:60:pi", "step:1500:60:occ", "step:900:45:pi", "step:900:45:occ", "compare"}) {
    ASSERT_TRUE(campaign["steps"].contains(key)) << key << ": " << campaign["steps"].dump();
    EXPECT_EQ(campaign["steps"][key]["status"], "done") << key;
  }

  const auto rr = c.get("/api/v1/campaigns/" + std::to_string(id) + "/report");
  ASSERT_EQ(rr.status, 200) << rr.body;
  const json report = rr.json();
  EXPECT_EQ(report["campaign"]["id"], id);
  // The family: both identified models, with their Bode curves.
  ASSERT_EQ(report["family"]["models"].size(), 2u);
  for (const auto& m : report["family"]["models"]) {
    EXPECT_EQ(m["bode"]["mag_db"].size(), m["bode"]["f_hz"].size());
    EXPECT_GT(m["bode"]["f_hz"].size(), 50u);
  }
  EXPECT_EQ(report["mode_removal"].size(), 2u);
  // Each design, validated on both models of the family.
  std::map<std::string, std::int64_t> controller_of;
  ASSERT_EQ(report["designs"].size(), 4u);
  for (const auto& d : report["designs"]) {
    controller_of[d["label"]] = d["controller_id"];
    EXPECT_EQ(d["validation"]["models"].size(), 2u) << d.dump();
  }
  EXPECT_FALSE(report["designs"][0]["iterations"].is_null());

  // Table 3, in the paper's order (45 psi first).
  const json& rows = report["table3"]["rows"];
  ASSERT_EQ(rows.size(), 2u) << report["table3"].dump();
  EXPECT_EQ(rows[0]["rpm"], 900);
  EXPECT_EQ(rows[0]["oil_psi"], 45);
  EXPECT_EQ(rows[1]["rpm"], 1500);
  const double band = report["table3"]["settling_band_deg"];
  for (const auto& row : rows) {
    for (const char* label : {"pi", "occ"}) {
      SCOPED_TRACE(row["rpm"].dump() + " rpm, " + label);
      const json& side = row[label];
      ASSERT_TRUE(side.is_object()) << row.dump();
      // Lineage: the deployment ran the design's controller on the experiment's bench, and the
      // experiment was recorded at the row's operating point.
      const json e = c.get("/api/v1/experiments/" + side["experiment_id"].dump()).json();
      const json d = c.get("/api/v1/deployments/" + side["deployment_id"].dump()).json();
      EXPECT_EQ(d["controller_id"], side["controller_id"]);
      EXPECT_EQ(side["controller_id"],
                controller_of[label == std::string("pi") ? "pi" : "dual_input"]);
      EXPECT_EQ(d["bench_id"], e["bench_id"]);
      EXPECT_EQ(e["bench_id"], row["bench_id"]);
      EXPECT_EQ(e["operating_point"]["rpm"], row["rpm"]) << e.dump();
      EXPECT_EQ(e["operating_point"]["oil_psi"], row["oil_psi"]);

      // The advance metrics against the stored samples: the overshoot is the largest excursion
      // past 20 deg after the step, and after the settling time every measurement is in the band.
      const json s =
          c.get("/api/v1/experiments/" + side["experiment_id"].dump() + "/samples").json();
      const json& adv = side["advance"];
      ASSERT_TRUE(adv.is_object());
      double peak = 0.0;
      bool outside_before = false;
      for (std::size_t i = 0; i < s["y"].size(); ++i) {
        const double t = s["y_time"][i], y = s["y"][i];
        if (t < kHold || t >= 2 * kHold) continue;
        peak = std::max(peak, y - 20.0);
        if (adv["settled"] == true) {
          const double settle = adv["settling_s"];
          if (t >= kHold + settle + 1e-9) {
            EXPECT_LE(std::abs(y - 20.0), band) << "at " << t << " s";
          } else if (std::abs(y - 20.0) > band) {
            outside_before = true;
          }
        }
      }
      EXPECT_DOUBLE_EQ(adv["overshoot_deg"].get<double>(), peak);
      if (adv["settled"] == true) {
        EXPECT_TRUE(outside_before);
      }
      EXPECT_GT(adv["effort_vs"].get<double>(), 0.0);
      ASSERT_TRUE(side["retard"].is_object());
    }
  }
  // The step overlays for the plots.
  EXPECT_EQ(report["steps"].size(), 4u);

  // The files the CLI wrote: a self-contained page and the table.
  const std::string html = read_file(report_dir / "report.html");
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(report_dir / "table3.csv"));
  EXPECT_EQ(json::parse(read_file(report_dir / "report.json"))["campaign"]["id"], id);
}

TEST_F(CampaignTest, BadStepsAndMissingReportsAreRefusedNamingTheField) {
  auto c = server_->client();
  auto created = c.post_json("/api/v1/campaigns", {{"name", "empty"}});
  ASSERT_EQ(created.status, 201) << created.body;
  const std::string base = "/api/v1/campaigns/" + created.json()["id"].dump();
  EXPECT_EQ(c.get(base + "/report").status, 404);
  auto bad_key = c.put_json(base + "/steps/Bad%20Key", {{"status", "done"}});
  EXPECT_EQ(bad_key.status, 400) << bad_key.body;
  auto bad_status = c.put_json(base + "/steps/family", {{"status", "finished"}});
  EXPECT_EQ(bad_status.status, 422);
  EXPECT_EQ(bad_status.json()["field"], "status");
  EXPECT_EQ(c.put_json("/api/v1/campaigns/999/steps/family", {{"status", "done"}}).status, 404);
  EXPECT_EQ(c.post_json("/api/v1/campaigns", {{"name", ""}}).status, 422);
  EXPECT_EQ(c.post_json("/api/v1/campaigns", {{"name", "x"}, {"extra", 1}}).status, 400);
  // Nothing was recorded by the refused calls.
  EXPECT_TRUE(c.get(base).json()["steps"].empty());

  // A compare job on a campaign with no steps gives an empty table, stored as its report.
  auto job =
      c.post_json("/api/v1/jobs", {{"kind", "compare"}, {"campaign_id", created.json()["id"]}});
  ASSERT_EQ(job.status, 202) << job.body;
  const json done = wait_for_job(c, job.json()["id"].get<std::int64_t>());
  ASSERT_EQ(done["status"], "succeeded") << done.dump();
  const auto report = c.get(base + "/report");
  ASSERT_EQ(report.status, 200);
  EXPECT_TRUE(report.json()["table3"]["rows"].empty());
  EXPECT_EQ(c.post_json("/api/v1/jobs", {{"kind", "compare"}, {"campaign_id", 999}}).status, 422);
  EXPECT_EQ(c.post_json("/api/v1/jobs", {{"kind", "compare"},
                                         {"campaign_id", created.json()["id"]},
                                         {"params", {{"settling_band_deg", -1}}}})
                .status,
            422);
}

}  // namespace
}  // namespace vvt::integration
