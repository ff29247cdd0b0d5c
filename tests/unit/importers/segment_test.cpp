// Segmentation on synthetic wrist paths: N reaches with rests between are N sequences, each from its rest through
// the closest approach and back; reaches with no rest between are split at the turn; a still hand has none.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "importers/segment.hpp"

namespace graspd::importers {
namespace {

constexpr double kHz = 100.0;

struct Path {
  std::vector<std::optional<core::Vec3>> wrist, object;
  std::vector<std::size_t> grasp_frames;  // the true closest approaches
};

// Rest at x = 0.45 m from the object at the origin; each reach goes to x = 0.15 m and back over reach_s, with a
// smooth (raised-cosine) profile that slows to a stop at both ends, or at constant speed (`linear`), holds hold_s
// at the object, then rests rest_s.
Path reaches(int count, double rest_s, bool linear = false, double reach_s = 1.0, double hold_s = 0.5) {
  Path p;
  const auto push = [&](double x) {
    p.wrist.push_back(core::Vec3{x, 0.0, 0.0});
    p.object.push_back(core::Vec3{});
  };
  const auto frames = [](double s) { return static_cast<int>(std::lround(s * kHz)); };
  const auto profile = [&](int i) {  // 0 → 1 over the reach
    const double u = static_cast<double>(i) / frames(reach_s);
    return linear ? u : (1 - std::cos(std::numbers::pi * u)) / 2;
  };
  for (int i = 0; i < frames(rest_s); ++i) push(0.45);
  for (int r = 0; r < count; ++r) {
    for (int i = 0; i < frames(reach_s); ++i) push(0.45 - 0.30 * profile(i));
    const std::size_t hold_start = p.wrist.size();
    for (int i = 0; i < frames(hold_s); ++i) push(0.15);
    p.grasp_frames.push_back(hold_start + static_cast<std::size_t>(frames(hold_s)) / 2);
    for (int i = 0; i < frames(reach_s); ++i) push(0.15 + 0.30 * profile(i));
    for (int i = 0; i < frames(rest_s); ++i) push(0.45);
  }
  return p;
}

TEST(Segment, EachReachBetweenRestsIsOneSequenceFromRestThroughTheGraspBackToRest) {
  const Path p = reaches(5, 0.8);
  const Segmentation s = segment_reaches(p.wrist, p.object, kHz);
  ASSERT_EQ(s.segments.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    const Segment& g = s.segments[k];
    EXPECT_TRUE(g.released);
    EXPECT_LT(g.onset, g.grasp);
    EXPECT_LT(g.grasp, g.end);
    EXPECT_NEAR(p.wrist[g.onset]->x, 0.45, 0.01) << "onset at rest, sequence " << k;
    EXPECT_NEAR(p.wrist[g.end]->x, 0.45, 0.01) << "end at rest, sequence " << k;
    EXPECT_NEAR(static_cast<double>(g.grasp), static_cast<double>(p.grasp_frames[k]), 30.0) << k;
    EXPECT_NEAR(g.closest_m, 0.15, 0.01);
    if (k > 0) {
      EXPECT_GT(g.onset, s.segments[k - 1].end);
    }
  }
}

TEST(Segment, ReachesWithNoRestBetweenAreSplitAtTheTurn) {
  const Path p = reaches(4, 0.0, true);  // back and forth at 0.3 m/s, never below the rest speed between reaches
  const Segmentation s = segment_reaches(p.wrist, p.object, kHz);
  ASSERT_EQ(s.segments.size(), 4u);
  for (std::size_t k = 1; k < 4; ++k) {
    EXPECT_EQ(s.segments[k].onset, s.segments[k - 1].end + 1) << "consecutive, no frame in two sequences";
    EXPECT_NEAR(p.wrist[s.segments[k - 1].end]->x, 0.45, 0.01) << "split where the hand turns back";
  }
}

TEST(Segment, AReachUnderWayAtEitherEndIsLeftOutOrMarkedUnreleased) {
  Path p = reaches(3, 0.5);
  p.wrist.resize(p.wrist.size() - 120);  // the take ends while the third hand is still near the object
  p.object.resize(p.wrist.size());
  Segmentation s = segment_reaches(p.wrist, p.object, kHz);
  ASSERT_EQ(s.segments.size(), 3u);
  EXPECT_FALSE(s.segments[2].released);
  EXPECT_TRUE(s.segments[1].released);
  const Path q = reaches(3, 0.5);
  const std::size_t cut = q.grasp_frames[0];  // the take starts during the first grasp
  s = segment_reaches(std::span(q.wrist).subspan(cut), std::span(q.object).subspan(cut), kHz);
  EXPECT_EQ(s.segments.size(), 2u);
  EXPECT_EQ(s.left_out_at_start, 1u);
}

TEST(Segment, AStillHandOrUnknownFramesGiveNoInventedReach) {
  const Path p = reaches(0, 5.0);
  EXPECT_TRUE(segment_reaches(p.wrist, p.object, kHz).segments.empty());
  Path q = reaches(3, 0.8);
  for (std::size_t i = 0; i < q.wrist.size(); i += 7) q.wrist[i].reset();  // scattered unknown frames
  EXPECT_EQ(segment_reaches(q.wrist, q.object, kHz).segments.size(), 3u);
}

}  // namespace
}  // namespace graspd::importers
