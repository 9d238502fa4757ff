// The order in which the link tries the --server replicas and how long it waits: round robin,
// at once to the next replica after a failed attempt, the first backoff after a lost link, and an
// exponential backoff per full pass over the list (not per replica), reset by a welcome.
#include <gtest/gtest.h>

#include <vector>

#include "server_rotation.hpp"

namespace vvt::agent {
namespace {

using std::chrono::milliseconds;

struct Step {
  std::size_t server;
  long delay_ms;
  bool operator==(const Step&) const = default;
};

std::ostream& operator<<(std::ostream& out, const Step& s) {
  return out << "{server " << s.server << ", " << s.delay_ms << " ms}";
}

Step fail(ServerRotation& r, bool link_was_up = false) {
  const auto next = r.failed(link_was_up);
  EXPECT_EQ(next.server, r.current());
  return {next.server, static_cast<long>(next.delay.count())};
}

TEST(ServerRotationTest, StartsOnTheFirstReplica) {
  EXPECT_EQ(ServerRotation(3).current(), 0u);
  EXPECT_THROW(ServerRotation(0), std::invalid_argument);
}

TEST(ServerRotationTest, DeadReplicasAreSkippedAtOnceAndEachFullPassBacksOffLonger) {
  ServerRotation r(3);
  std::vector<Step> steps;
  for (int i = 0; i < 12; ++i) steps.push_back(fail(r));
  const std::vector<Step> expected = {
      {1, 0}, {2, 0}, {0, 200},   // pass 1: only the pass's end waits
      {1, 0}, {2, 0}, {0, 400},   // pass 2
      {1, 0}, {2, 0}, {0, 800},   // pass 3
      {1, 0}, {2, 0}, {0, 1600},  // pass 4
  };
  EXPECT_EQ(steps, expected);
}

TEST(ServerRotationTest, TheBackoffIsCappedAtFiveSeconds) {
  ServerRotation r(2);
  long last = 0;
  for (int i = 0; i < 40; ++i) last = std::max(last, fail(r).delay_ms);
  EXPECT_EQ(last, 5000);
}

TEST(ServerRotationTest, ALostLinkMovesToTheNextReplicaAfterTheFirstBackoff) {
  ServerRotation r(3);
  r.welcomed();                              // on replica 0
  EXPECT_EQ(fail(r, true), (Step{1, 200}));  // spread the agents of a dead replica a little
  EXPECT_EQ(fail(r), (Step{2, 0}));
  EXPECT_EQ(fail(r), (Step{0, 200}));  // replica 0 (the lost one) closes the pass
  EXPECT_EQ(fail(r), (Step{1, 0}));
  EXPECT_EQ(fail(r), (Step{2, 0}));
  EXPECT_EQ(fail(r), (Step{0, 400}));
}

TEST(ServerRotationTest, AWelcomeResetsTheBackoffAndStartsANewPass) {
  ServerRotation r(2);
  for (int i = 0; i < 8; ++i) fail(r);  // four passes: the next would wait 3.2 s
  EXPECT_EQ(r.current(), 0u);
  EXPECT_EQ(fail(r), (Step{1, 0}));
  r.welcomed();                              // replica 1 answered
  EXPECT_EQ(fail(r, true), (Step{0, 200}));  // its link lost: replica 0 next
  EXPECT_EQ(fail(r), (Step{1, 200}));        // a pass over both ends: 0.2 s, not 6.4 s
  EXPECT_EQ(fail(r), (Step{0, 0}));
  EXPECT_EQ(fail(r), (Step{1, 400}));
}

TEST(ServerRotationTest, OneReplicaIsThePlainExponentialBackoff) {
  ServerRotation r(1);
  r.welcomed();
  EXPECT_EQ(fail(r, true), (Step{0, 200}));
  EXPECT_EQ(fail(r), (Step{0, 400}));
  EXPECT_EQ(fail(r), (Step{0, 800}));
  r.welcomed();
  EXPECT_EQ(fail(r, true), (Step{0, 200}));
  EXPECT_EQ(r.failovers(), 0);  // welcomed twice by the same server
}

TEST(ServerRotationTest, FailoversCountWelcomesByAnotherReplica) {
  ServerRotation r(3);
  r.welcomed();  // the first connection is no failover
  EXPECT_EQ(r.failovers(), 0);
  fail(r, true);
  fail(r);       // replica 1 down
  r.welcomed();  // on replica 2
  EXPECT_EQ(r.failovers(), 1);
  fail(r, true);  // lost: replica 0 next
  fail(r);        // down: replica 1
  fail(r);        // down: replica 2 again
  r.welcomed();   // back where it was: no failover
  EXPECT_EQ(r.failovers(), 1);
  fail(r, true);
  r.welcomed();  // replica 0
  EXPECT_EQ(r.failovers(), 2);
}

}  // namespace
}  // namespace vvt::agent
