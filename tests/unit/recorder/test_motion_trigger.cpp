// The motion trigger: onset after the speed stays above the onset speed for the hold, offset after it stays
// below the offset speed for its hold, configurable thresholds, and the pre-roll ring's span.
#include "recorder/motion_trigger.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace graspd::recorder {
namespace {

constexpr core::Nanos kMs = core::kNsPerMs;

// A wrist track sampled every 10 ms: x moves at speed_mps[k] during segment k, each segment lasting seg_ms[k].
struct Track {
  core::Nanos t_ns = 0;
  double x_m = 0.0;
  std::vector<std::pair<core::Nanos, MotionEdge>> edges;
  std::vector<core::Nanos> edge_starts;

  void run(MotionTrigger& trigger, double speed_mps, int ms) {
    for (int i = 0; i < ms / 10; ++i) {
      t_ns += 10 * kMs;
      x_m += speed_mps * 0.010;
      const MotionEdge e = trigger.update(t_ns, core::Vec3{x_m, 0.0, 1.0});
      if (e != MotionEdge::none) {
        edges.emplace_back(t_ns, e);
        edge_starts.push_back(trigger.edge_ns());
      }
    }
  }
};

TEST(MotionTrigger, OnsetOnlyAfterTheSpeedHoldsAboveTheOnsetSpeedFor50ms) {
  MotionTrigger trigger;
  Track track;
  track.run(trigger, 0.0, 500);
  track.run(trigger, 0.5, 30);  // a 30 ms flick: too short
  track.run(trigger, 0.0, 300);
  EXPECT_TRUE(track.edges.empty());
  const core::Nanos move_ns = track.t_ns;
  track.run(trigger, 0.5, 400);
  ASSERT_EQ(track.edges.size(), 1u);
  EXPECT_EQ(track.edges[0].second, MotionEdge::onset);
  EXPECT_TRUE(trigger.moving());
  // The onset is confirmed 50 ms after the first fast frame, and edge_ns names that first fast frame.
  EXPECT_GE(track.edges[0].first - track.edge_starts[0], 50 * kMs);
  EXPECT_LE(track.edges[0].first - track.edge_starts[0], 60 * kMs);
  EXPECT_GT(track.edge_starts[0], move_ns);
  EXPECT_LE(track.edge_starts[0], move_ns + 30 * kMs);
  ASSERT_TRUE(trigger.speed_mps());
  EXPECT_NEAR(*trigger.speed_mps(), 0.5, 1e-6);
}

TEST(MotionTrigger, OffsetOnlyAfterTheSpeedStaysBelowTheOffsetSpeedFor300ms) {
  MotionTrigger trigger;
  Track track;
  track.run(trigger, 0.0, 400);
  track.run(trigger, 0.4, 300);
  ASSERT_EQ(track.edges.size(), 1u);
  track.run(trigger, 0.1, 500);  // slower, but above the offset speed: still moving
  track.run(trigger, 0.0, 200);  // still for 200 ms: not yet
  track.run(trigger, 0.4, 100);
  EXPECT_EQ(track.edges.size(), 1u);
  const core::Nanos stop_ns = track.t_ns;
  track.run(trigger, 0.0, 500);
  ASSERT_EQ(track.edges.size(), 2u);
  EXPECT_EQ(track.edges[1].second, MotionEdge::offset);
  EXPECT_FALSE(trigger.moving());
  EXPECT_GE(track.edges[1].first - track.edge_starts[1], 300 * kMs);
  EXPECT_GT(track.edge_starts[1], stop_ns);
  EXPECT_LE(track.edge_starts[1], stop_ns + 30 * kMs);
}

TEST(MotionTrigger, ThresholdsAndHoldsAreConfigurable) {
  MotionTriggerOptions o;
  o.onset_speed_mps = 1.0;
  o.onset_hold_ns = 100 * kMs;
  MotionTrigger trigger(o);
  Track track;
  track.run(trigger, 0.0, 400);
  track.run(trigger, 0.5, 500);  // above the default onset speed, below this one
  EXPECT_TRUE(track.edges.empty());
  track.run(trigger, 1.5, 80);   // fast enough, not for 100 ms
  EXPECT_TRUE(track.edges.empty());
  track.run(trigger, 0.5, 100);
  track.run(trigger, 1.5, 150);
  ASSERT_EQ(track.edges.size(), 1u);
  EXPECT_GE(track.edges[0].first - track.edge_starts[0], 100 * kMs);
}

TEST(MotionTrigger, ATrackThatBeginsMidMotionArmsOnlyAfterTheWristWasStill) {
  MotionTrigger trigger;
  Track track;
  track.run(trigger, 0.5, 600);  // already reaching when the session begins: no onset half way
  track.run(trigger, 0.0, 200);  // still, but not for the offset hold
  track.run(trigger, 0.5, 300);
  EXPECT_TRUE(track.edges.empty());
  EXPECT_FALSE(trigger.armed());
  track.run(trigger, 0.0, 400);
  EXPECT_TRUE(trigger.armed());
  track.run(trigger, 0.5, 300);
  ASSERT_EQ(track.edges.size(), 1u);
  EXPECT_EQ(track.edges[0].second, MotionEdge::onset);
}

TEST(MotionTrigger, AGapInTheFramesRestartsTheSpeed) {
  MotionTrigger trigger;
  trigger.update(0, {0.0, 0.0, 1.0});
  trigger.update(10 * kMs, {0.0, 0.0, 1.0});
  trigger.update(30 * kMs, {0.0, 0.0, 1.0});
  // 1 m further after a 1 s gap: no speed is computed across the gap.
  EXPECT_EQ(trigger.update(1030 * kMs, {1.0, 0.0, 1.0}), MotionEdge::none);
  EXPECT_EQ(trigger.update(1040 * kMs, {1.0, 0.0, 1.0}), MotionEdge::none);
  EXPECT_FALSE(trigger.moving());
}

TEST(PreRollBuffer, KeepsOnlyItsSpanAndHandsBackWhatFollowsTheCut) {
  PreRollBuffer ring(500 * kMs);
  for (int i = 0; i <= 200; ++i) {
    const core::Nanos t = i * 10 * kMs;
    v1::ClipFrame f;
    f.set_t_ns(t);
    ring.push_frame(f, t);
    v1::RawChunk r;
    r.set_host_ns(t);
    ring.push_raw(r, t);
  }
  EXPECT_EQ(ring.size(), 2u * 51u);  // 1.5 s .. 2.0 s inclusive, frame and raw
  const auto taken = ring.take(1800 * kMs);
  ASSERT_EQ(taken.size(), 2u * 21u);
  EXPECT_EQ(taken.front().t_ns, 1800 * kMs);
  EXPECT_EQ(taken.back().t_ns, 2000 * kMs);
  EXPECT_TRUE(std::holds_alternative<v1::ClipFrame>(taken.front().item));
  EXPECT_EQ(ring.size(), 0u);
}

}  // namespace
}  // namespace graspd::recorder
