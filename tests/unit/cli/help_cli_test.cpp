// Every vvtctl verb answers --help: its synopsis and options on stdout, exit 0, nothing on stderr,
// and nothing else done (an online verb does not try to reach a server).

#include "cli_runner.hpp"

#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

using namespace vvt::cli_testing;

// The verbs vvtctl lists in its own usage ("  VERB ...: summary").
std::vector<std::string> listed_verbs() {
  const CliRun r = vvtctl("--help");
  EXPECT_EQ(r.code, 0) << r.err;
  std::vector<std::string> verbs;
  std::istringstream in(r.out);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("  ", 0) != 0) continue;
    std::istringstream words(line);
    std::string verb;
    words >> verb;
    if (!verb.empty() && verb.back() == ':') verb.pop_back();  // "health: server status"
    verbs.push_back(verb);
  }
  return verbs;
}

TEST(HelpCli, EveryListedVerbPrintsItsHelpAndExitsZero) {
  const std::vector<std::string> verbs = listed_verbs();
  ASSERT_GE(verbs.size(), 15u);
  for (const std::string& verb : verbs) {
    for (const char* flag : {"--help", "-h"}) {
      // The server address points nowhere: --help must not connect.
      const CliRun r = vvtctl(verb + " " + flag + " --server http://127.0.0.1:1");
      EXPECT_EQ(r.code, 0) << verb << " " << flag << ": " << r.err;
      EXPECT_TRUE(r.err.empty()) << verb << ": " << r.err;
      EXPECT_EQ(r.out.rfind(verb, 0), 0u) << verb << ": help must start with the verb: " << r.out;
      EXPECT_GT(r.out.size(), verb.size() + 20) << verb;
    }
  }
}

TEST(HelpCli, DesignHelpNamesTheDomainOptionAndItsDefault) {
  const CliRun r = vvtctl("design --help");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("--domain continuous|discrete"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(the default)"), std::string::npos) << r.out;
}

TEST(HelpCli, OnlineVerbsDocumentServerAndToken) {
  const CliRun r = vvtctl("jobs --help");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("--server URL"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--token T"), std::string::npos) << r.out;
}

}  // namespace
