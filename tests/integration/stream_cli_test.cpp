// vvtctl stream against a real server and a real agent over the real stream WebSocket: every
// printed line is a JSON object of one tick, the ticks follow on without a gap, and with
// --experiment the lines are exactly the experiment's recorded ticks as the server stores them;
// behind a reverse proxy that serves the server under a path prefix, the stream is opened under
// that prefix too.
#include <gtest/gtest.h>

#include <cmath>
#include <future>
#include <sstream>

#include <nlohmann/json.hpp>

#include "agent_fixture.hpp"
#include "prefix_proxy.hpp"

namespace vvt::integration {
namespace {

using nlohmann::json;

class StreamCliTest : public AgentFixture {
 protected:
  std::pair<int, std::string> vvtctl_stream(const std::string& options) {
    return vvtctl_stream_via(server_->url(), options);
  }
  std::pair<int, std::string> vvtctl_stream_via(const std::string& server,
                                                const std::string& options) {
    return run_command(std::string(VVTCTL_PATH) + " stream --server " + server + " --token " +
                       kAdminToken + " " + options + " 2>" + (dir_ / "stream.err").string());
  }
  std::string stream_errors() const {
    std::ifstream in(dir_ / "stream.err");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
};

std::vector<json> lines_of(const std::string& out) {
  std::vector<json> lines;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    json j = json::parse(line, nullptr, false);
    EXPECT_TRUE(j.is_object()) << "not a JSON object: " << line;
    if (j.is_object()) lines.push_back(std::move(j));
  }
  return lines;
}

TEST_F(StreamCliTest, PrintsContiguousTicksOfABench) {
  auto c = server_->client();
  const Bench b = make_bench(c, "watched");
  start_agent(b, "watched", server_->port(), {"--accelerated", "2"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("watched");
  const auto [code, out] = vvtctl_stream("--bench " + std::to_string(b.id) + " --count 300");
  ASSERT_EQ(code, 0) << stream_errors();
  const auto lines = lines_of(out);
  ASSERT_EQ(lines.size(), 300u) << out.substr(0, 2000);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const json& l = lines[i];
    EXPECT_EQ(l["bench_id"], b.id);
    EXPECT_TRUE(l["r"].is_number() && l["u"].is_number()) << l.dump();
    EXPECT_TRUE(l["y"].is_number() || l["y"].is_null()) << l.dump();
    EXPECT_FALSE(l.contains("experiment_id")) << "an idle bench runs no experiment";
    if (i > 0) {  // one tick after the other: no gap, no repeat
      EXPECT_NEAR(l["t"].get<double>() - lines[i - 1]["t"].get<double>(), 0.005, 1e-9)
          << "between lines " << i - 1 << " and " << i;
    }
  }
  EXPECT_EQ(stream_errors(), "");  // nothing dropped

  // --duration ends a stream of a bench that sends nothing.
  const Bench quiet = make_bench(c, "quiet");
  const auto started = std::chrono::steady_clock::now();
  const auto [quiet_code, quiet_out] =
      vvtctl_stream("--bench " + std::to_string(quiet.id) + " --duration 1");
  EXPECT_EQ(quiet_code, 0) << stream_errors();
  EXPECT_EQ(quiet_out, "");
  EXPECT_GE(std::chrono::steady_clock::now() - started, std::chrono::seconds(1));
}

TEST_F(StreamCliTest, FollowsOneExperimentsRecordedTicksToItsEnd) {
  auto c = server_->client();
  const Bench b = make_bench(c, "experiment");
  start_agent(b, "experiment", server_->port(), {"--accelerated", "2", "--seed", "4"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("experiment");
  // 4 s of settling (2 s at x2) leave the stream time to subscribe before the record starts.
  auto r = c.post_json("/api/v1/benches/" + std::to_string(b.id) + "/experiments",
                       {{"plan", prbs_plan(8, 1, 4.0)}});
  ASSERT_EQ(r.status, 201) << r.body;
  const auto id = r.json()["id"].get<std::int64_t>();
  auto streamed = std::async(std::launch::async, [&] {
    return vvtctl_stream("--bench " + std::to_string(b.id) + " --experiment " + std::to_string(id) +
                         " --duration 60");
  });
  const json e = wait_finished(c, id, std::chrono::seconds(120));
  ASSERT_EQ(e["status"], "complete") << e.dump();
  ASSERT_EQ(streamed.wait_for(std::chrono::seconds(30)), std::future_status::ready)
      << "vvtctl stream did not end with the experiment";
  const auto [code, out] = streamed.get();
  ASSERT_EQ(code, 0) << stream_errors();
  const auto lines = lines_of(out);
  const json s = c.get("/api/v1/experiments/" + std::to_string(id) + "/samples").json();
  ASSERT_EQ(lines.size(), s["r"].size()) << stream_errors();
  for (std::size_t k = 0; k < lines.size(); ++k) {
    ASSERT_EQ(lines[k]["experiment_id"], id);
    ASSERT_EQ(lines[k]["k"], k) << "the record's ticks in order, none missing";
    EXPECT_EQ(lines[k]["r"], s["r"][k]);  // the very samples stored, bit for bit
    EXPECT_EQ(lines[k]["u"], s["u"][k]);
  }

  // A finished experiment cannot be followed.
  const auto [late_code, late_out] =
      vvtctl_stream("--bench " + std::to_string(b.id) + " --experiment " + std::to_string(id));
  EXPECT_EQ(late_code, 1);
  EXPECT_NE(stream_errors().find("not running"), std::string::npos) << stream_errors();
}

TEST_F(StreamCliTest, OpensTheStreamUnderThePathPrefixOfTheServerUrl) {
  auto c = server_->client();
  const Bench b = make_bench(c, "proxied");
  start_agent(b, "proxied", server_->port(), {"--accelerated", "2"});
  ASSERT_TRUE(wait_until([&] { return connected(c, b.id); })) << agent_log("proxied");
  PrefixProxy proxy(server_->port(), "/vvt");
  const auto [code, out] =
      vvtctl_stream_via(proxy.url(), "--bench " + std::to_string(b.id) + " --count 50");
  const auto targets = proxy.targets();
  std::string seen;
  for (const auto& t : targets) seen += " " + t;
  ASSERT_EQ(code, 0) << stream_errors() << "; the proxy received:" << seen;
  EXPECT_EQ(lines_of(out).size(), 50u);
  bool ticket = false, stream = false;
  for (const auto& t : targets) {
    EXPECT_EQ(t.rfind("/vvt/", 0), 0u) << "a request outside the prefix: " << t;
    ticket = ticket || t == "/vvt/api/v1/stream/tickets";
    stream = stream || t.rfind("/vvt/api/v1/stream?ticket=", 0) == 0;
  }
  EXPECT_TRUE(ticket) << seen;
  EXPECT_TRUE(stream) << "the WebSocket went elsewhere:" << seen;
}

}  // namespace
}  // namespace vvt::integration
