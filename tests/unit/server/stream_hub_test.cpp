// The stream's subscriber buffers: contiguous telemetry merges into one frame; a jump of the bench
// clock or a new experiment phase starts another (nothing is dropped for it), and the buffer is
// bounded.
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

TEST(StreamSubscriber, MergesContiguousTicksAndStartsANewFrameAtAClockJump) {
  StreamSubscriber s;
  s.offer(1, ticks(10.0, 20));
  s.offer(1, ticks(10.1, 20));  // 10.0 + 20 x 5 ms: contiguous
  auto frames = s.take();
  ASSERT_EQ(frames.count(1), 1u);
  ASSERT_EQ(frames[1].frames.size(), 1u);
  EXPECT_EQ(frames[1].frames[0].r.size(), 40u);
  EXPECT_DOUBLE_EQ(frames[1].frames[0].t0_s, 10.0);
  EXPECT_EQ(frames[1].dropped, 0);
  s.offer(1, ticks(20.0, 20));
  s.offer(1, ticks(0.0, 20));  // the simulated bench restarted: a new clock
  frames = s.take();
  ASSERT_EQ(frames[1].frames.size(), 2u);
  EXPECT_DOUBLE_EQ(frames[1].frames[0].t0_s, 20.0);
  EXPECT_DOUBLE_EQ(frames[1].frames[1].t0_s, 0.0);
  EXPECT_EQ(frames[1].frames[1].r.size(), 20u);
  EXPECT_EQ(frames[1].dropped, 0);
  EXPECT_TRUE(s.take().empty());
}

TEST(StreamSubscriber, KeepsAnExperimentsRecordedTicksApartFromTheSettling) {
  StreamSubscriber s;
  auto settle = ticks(1.0, 20);
  settle.experiment_id = 7;
  auto recorded = ticks(1.1, 20);  // the same clock, but the record starts here
  recorded.experiment_id = 7;
  recorded.first_tick = 0;
  auto more = ticks(1.2, 20);
  more.experiment_id = 7;
  more.first_tick = 20;
  s.offer(3, settle);
  s.offer(3, recorded);
  s.offer(3, more);
  auto frames = s.take();
  ASSERT_EQ(frames[3].frames.size(), 2u);
  EXPECT_FALSE(frames[3].frames[0].first_tick.has_value());
  EXPECT_EQ(frames[3].frames[1].first_tick, 0);
  EXPECT_EQ(frames[3].frames[1].r.size(), 40u);
  EXPECT_EQ(frames[3].frames[1].experiment_id, 7);
}

TEST(StreamSubscriber, KeepsOnlyTheLast30SecondsForASlowReader) {
  StreamSubscriber s;
  for (int k = 0; k < 400; ++k) s.offer(2, ticks(0.1 * k, 20));  // 40 s unread
  auto frames = s.take();
  ASSERT_EQ(frames[2].frames.size(), 1u);
  EXPECT_EQ(frames[2].frames[0].r.size(), StreamSubscriber::kMaxTicks);
  EXPECT_EQ(frames[2].dropped, 8000 - static_cast<std::int64_t>(StreamSubscriber::kMaxTicks));
  EXPECT_NEAR(frames[2].frames[0].t0_s, 10.0, 1e-9);
  // Also across frames: the oldest frames go first.
  for (int k = 0; k < 400; ++k) s.offer(2, ticks(k % 2 == 0 ? 0.0 : 100.0, 20));
  frames = s.take();
  std::size_t kept = 0;
  for (const auto& f : frames[2].frames) kept += f.r.size();
  EXPECT_EQ(kept, StreamSubscriber::kMaxTicks);
  EXPECT_EQ(frames[2].dropped, 8000 - static_cast<std::int64_t>(StreamSubscriber::kMaxTicks));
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
