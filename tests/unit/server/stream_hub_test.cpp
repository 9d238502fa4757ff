// The stream's subscriber buffers: contiguous telemetry merges into one frame, a jump of the bench
// clock starts a new one (the older ticks are dropped and counted), and the buffer is bounded.
#include <gtest/gtest.h>

#include "stream_hub.hpp"

namespace vvt::server {
namespace {

api::agent::Telemetry ticks(double t0, int n) {
  api::agent::Telemetry t;
  t.t0_s = t0;
  t.dt_s = 0.005;
  for (int i = 0; i < n; ++i) {
    t.r.push_back(i);
    t.u.push_back(2.5);
    t.y.push_back(i);
  }
  return t;
}

TEST(StreamSubscriber, MergesContiguousTicksAndRestartsAtAClockJump) {
  StreamSubscriber s;
  s.offer(1, ticks(10.0, 20));
  s.offer(1, ticks(10.1, 20));  // 10.0 + 20 x 5 ms: contiguous
  auto frames = s.take();
  ASSERT_EQ(frames.count(1), 1u);
  EXPECT_EQ(frames[1].telemetry.r.size(), 40u);
  EXPECT_DOUBLE_EQ(frames[1].telemetry.t0_s, 10.0);
  EXPECT_EQ(frames[1].dropped, 0);
  s.offer(1, ticks(20.0, 20));
  s.offer(1, ticks(0.0, 20));  // the simulated bench restarted: a new clock
  frames = s.take();
  EXPECT_EQ(frames[1].telemetry.r.size(), 20u);
  EXPECT_DOUBLE_EQ(frames[1].telemetry.t0_s, 0.0);
  EXPECT_EQ(frames[1].dropped, 20);
  EXPECT_TRUE(s.take().empty());
}

TEST(StreamSubscriber, KeepsOnlyTheLast30SecondsForASlowReader) {
  StreamSubscriber s;
  for (int k = 0; k < 400; ++k) s.offer(2, ticks(0.1 * k, 20));  // 40 s unread
  auto frames = s.take();
  EXPECT_EQ(frames[2].telemetry.r.size(), StreamSubscriber::kMaxTicks);
  EXPECT_EQ(frames[2].dropped, 8000 - static_cast<std::int64_t>(StreamSubscriber::kMaxTicks));
  EXPECT_NEAR(frames[2].telemetry.t0_s, 10.0, 1e-9);
}

TEST(StreamHub, TicketsAreSingleUse) {
  StreamHub hub;
  const std::string t = hub.issue_ticket(Principal{Role::viewer, 3, "v"});
  const auto first = hub.redeem_ticket(t);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->token_id, 3);
  EXPECT_FALSE(hub.redeem_ticket(t));
  EXPECT_FALSE(hub.redeem_ticket("vvt_made-up"));
}

}  // namespace
}  // namespace vvt::server
