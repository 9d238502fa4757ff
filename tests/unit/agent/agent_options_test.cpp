// vvt-agent's --server list: comma-separated, the flag repeated, or both, in order; from
// VVT_AGENT_SERVER when the command line has none; an empty, malformed or repeated entry refused
// with a message that names it.
#include <gtest/gtest.h>

#include <cstdlib>

#include "agent_options.hpp"

namespace vvt::agent {
namespace {

std::vector<std::string> with_servers(std::vector<std::string> servers) {
  std::vector<std::string> args;
  for (auto& s : servers) {
    args.emplace_back("--server");
    args.push_back(std::move(s));
  }
  args.insert(args.end(), {"--token", "t", "--bench", "b"});
  return args;
}

std::vector<std::string> texts(const AgentOptions& o) {
  std::vector<std::string> out;
  for (const auto& s : o.servers) out.push_back(s.text());
  return out;
}

// The message of the UsageError that parsing throws ("" if it does not throw).
std::string refusal(const std::vector<std::string>& args) {
  try {
    parse_agent_options(args);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

class AgentOptionsTest : public ::testing::Test {
 protected:
  void SetUp() override { unsetenv("VVT_AGENT_SERVER"); }
  void TearDown() override { unsetenv("VVT_AGENT_SERVER"); }
};

TEST_F(AgentOptionsTest, OneServerKeepsItsHostPortAndDefaultPath) {
  const AgentOptions o = parse_agent_options(with_servers({"ws://10.0.0.5:8080"}));
  ASSERT_EQ(o.servers.size(), 1u);
  EXPECT_EQ(o.servers[0].host, "10.0.0.5");
  EXPECT_EQ(o.servers[0].port, "8080");
  EXPECT_EQ(o.servers[0].path, "/api/v1/agents/connect");
  const AgentOptions p = parse_agent_options(with_servers({"ws://h:1/proxy/agents"}));
  EXPECT_EQ(p.servers[0].path, "/proxy/agents");
}

TEST_F(AgentOptionsTest, ACommaSeparatedListKeepsItsOrder) {
  const AgentOptions o =
      parse_agent_options(with_servers({"ws://a:1,ws://b:2/x, ws://c:3"}));  // a space allowed
  EXPECT_EQ(texts(o), (std::vector<std::string>{"ws://a:1/api/v1/agents/connect", "ws://b:2/x",
                                                "ws://c:3/api/v1/agents/connect"}));
}

TEST_F(AgentOptionsTest, TheRepeatedFlagAddsInOrderAndMixesWithLists) {
  const AgentOptions o = parse_agent_options(with_servers({"ws://a:1", "ws://b:2,ws://c:3"}));
  EXPECT_EQ(texts(o), (std::vector<std::string>{"ws://a:1/api/v1/agents/connect",
                                                "ws://b:2/api/v1/agents/connect",
                                                "ws://c:3/api/v1/agents/connect"}));
  // The --flag=value form counts like the separated one.
  const AgentOptions p = parse_agent_options(
      {"--server=ws://a:1", "--server", "ws://b:2", "--token", "t", "--bench", "b"});
  EXPECT_EQ(p.servers.size(), 2u);
  EXPECT_EQ(p.servers[1].host, "b");
}

TEST_F(AgentOptionsTest, TheEnvironmentGivesAListUnlessTheCommandLineHasOne) {
  setenv("VVT_AGENT_SERVER", "ws://e1:1,ws://e2:2", 1);
  const AgentOptions from_env = parse_agent_options({"--token", "t", "--bench", "b"});
  ASSERT_EQ(from_env.servers.size(), 2u);
  EXPECT_EQ(from_env.servers[1].host, "e2");
  const AgentOptions from_args = parse_agent_options(with_servers({"ws://c:3"}));
  ASSERT_EQ(from_args.servers.size(), 1u);
  EXPECT_EQ(from_args.servers[0].host, "c");
}

TEST_F(AgentOptionsTest, EmptyEntriesAreRefusedByPosition) {
  EXPECT_EQ(refusal(with_servers({"ws://a:1,,ws://b:2"})),
            "--server: entry 2 of 'ws://a:1,,ws://b:2' is empty");
  EXPECT_EQ(refusal(with_servers({"ws://a:1,"})), "--server: entry 2 of 'ws://a:1,' is empty");
  EXPECT_EQ(refusal(with_servers({""})), "--server: entry 1 of '' is empty");
  // Positions count across repeated flags.
  EXPECT_EQ(refusal(with_servers({"ws://a:1", " "})), "--server: entry 2 of ' ' is empty");
  EXPECT_EQ(refusal({"--token", "t", "--bench", "b"}), "--server ws://HOST:PORT is required");
}

TEST_F(AgentOptionsTest, MalformedEntriesAreRefusedNamingThem) {
  EXPECT_EQ(refusal(with_servers({"ws://a:1,http://b:2"})),
            "--server: entry 2 'http://b:2' must start with ws://");
  EXPECT_EQ(refusal(with_servers({"ws://a"})), "--server: entry 1 'ws://a' needs HOST:PORT");
  EXPECT_EQ(refusal(with_servers({"ws://:80"})), "--server: entry 1 'ws://:80' needs HOST:PORT");
  EXPECT_EQ(refusal(with_servers({"ws://a:", "ws://b:1"})),
            "--server: entry 1 'ws://a:' needs HOST:PORT");
  EXPECT_EQ(refusal(with_servers({"ws://a:1", "ws://b:http"})),
            "--server: entry 2 'ws://b:http' port must be within 1..65535");
  EXPECT_EQ(refusal(with_servers({"ws://b:70000"})),
            "--server: entry 1 'ws://b:70000' port must be within 1..65535");
  EXPECT_EQ(refusal(with_servers({"ws://b:0"})),
            "--server: entry 1 'ws://b:0' port must be within 1..65535");
  EXPECT_EQ(refusal(with_servers({"wss://b:1"})),
            "--server: entry 1 'wss://b:1' must start with ws://");
}

TEST_F(AgentOptionsTest, AReplicaListedTwiceIsRefused) {
  EXPECT_EQ(refusal(with_servers({"ws://a:1,ws://b:2", "ws://a:1/api/v1/agents/connect"})),
            "--server: entry 3 'ws://a:1/api/v1/agents/connect' is listed twice");
  // Another path on the same host and port is another endpoint (e.g. behind a proxy).
  EXPECT_EQ(parse_agent_options(with_servers({"ws://a:1/x,ws://a:1/y"})).servers.size(), 2u);
}

TEST_F(AgentOptionsTest, TheHelpDocumentsBothListForms) {
  const std::string usage = agent_usage();
  EXPECT_NE(usage.find("--server ws://HOST:PORT[/PATH][,ws://...]"), std::string::npos) << usage;
  EXPECT_NE(usage.find("comma-separated or the flag repeated"), std::string::npos) << usage;
  EXPECT_NE(usage.find("round robin"), std::string::npos) << usage;
}

}  // namespace
}  // namespace vvt::agent
