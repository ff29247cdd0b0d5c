// Live use: the choice does not flicker between near-equal tags, it does switch when a tag is clearly better or
// the current one leaves C2, and the blended handshape moves smoothly (bounded change per step, no overshoot).
#include <gtest/gtest.h>

#include <cmath>

#include "matcher/live_matcher.hpp"

namespace graspd::matcher {
namespace {

constexpr core::Nanos kFrameNs = 8'333'333;  // 120 Hz
const ObjectBox kBox{{0.4, 0.0, 0.9}, {0.08, 0.08, 0.2}};
const core::Vec3 kFar{0.4, 0.0, 1.5};
const core::Vec3 kInside{0.4, 0.0, 0.9};

ArmComponents arm_at(double angle_rad) {  // forearm direction swept in the x–y plane
  return {{0, 0, 1}, {0, 1, 0}, {std::cos(angle_rad), std::sin(angle_rad), 0}};
}

Tag tag(const std::string& clip, double angle, double cf, double hand) {
  return {clip, 0, arm_at(angle), cf, {std::vector<double>(22, hand), std::nullopt}};
}

std::shared_ptr<const MoveTree> tree_of(std::vector<Tag> tags) {
  auto t = MoveTree::build(std::move(tags));
  EXPECT_TRUE(t.ok());
  return std::make_shared<const MoveTree>(std::move(t.value()));
}

// Two far-band tags 0.02 rad apart and a query that wobbles between them for two seconds.
int switches_on_wobble(double margin) {
  auto tree = tree_of({tag("A", 0.00, 0.9, 0.1), tag("B", 0.02, 0.9, 1.2), tag("C", 1.5, 0.05, 1.5)});
  LiveParams params;
  params.switch_margin = margin;
  LiveMatcher live(tree, params);
  int switches = 0;
  for (int i = 0; i < 240; ++i) {
    const double angle = 0.01 + ((i % 2) ? 0.004 : -0.004);  // nearer A, then nearer B, ...
    const Prediction p = live.update({arm_at(angle), kFar, kBox, i * kFrameNs});
    EXPECT_TRUE(p.valid);
    EXPECT_EQ(p.zone, Zone::far);
    switches += p.switched;
  }
  return switches;
}

TEST(LiveMatcher, DoesNotFlickerBetweenNearEqualTags) {
  EXPECT_EQ(switches_on_wobble(0.05), 0);
  EXPECT_GT(switches_on_wobble(0.0), 200);  // without the margin the same input flips nearly every frame
}

TEST(LiveMatcher, SwitchesWhenAnotherTagIsClearlyNearer) {
  auto tree = tree_of({tag("A", 0.0, 0.9, 0.1), tag("B", 0.5, 0.9, 1.2)});
  LiveMatcher live(tree);
  EXPECT_EQ(live.update({arm_at(0.0), kFar, kBox, 0}).clip, "A");
  EXPECT_EQ(live.update({arm_at(0.26), kFar, kBox, kFrameNs}).clip, "A");  // B only slightly nearer: kept
  const Prediction p = live.update({arm_at(0.45), kFar, kBox, 2 * kFrameNs});
  EXPECT_EQ(p.clip, "B");
  EXPECT_TRUE(p.switched);
  EXPECT_NEAR(p.distance, 2 * std::sin(0.05 / 2), 1e-12);
}

TEST(LiveMatcher, SwitchesAtOnceWhenTheCurrentTagLeavesC2) {
  auto tree = tree_of({tag("open", 0.0, 0.9, 0.1), tag("fist", 0.3, 0.05, 1.5)});
  LiveMatcher live(tree);
  EXPECT_EQ(live.update({arm_at(0.0), kFar, kBox, 0}).clip, "open");
  const Prediction p = live.update({arm_at(0.0), kInside, kBox, kFrameNs});  // the wrist enters the box
  EXPECT_EQ(p.zone, Zone::inside);
  EXPECT_EQ(p.clip, "fist");
  EXPECT_TRUE(p.switched);
  EXPECT_FALSE(p.fallback);
  EXPECT_EQ(p.tree_version, tree->version_hex());
}

TEST(LiveMatcher, BlendedHandMovesSmoothlyTowardTheChoiceWithoutOvershoot) {
  auto tree = tree_of({tag("open", 0.0, 0.9, 0.1), tag("fist", 0.3, 0.05, 1.5)});
  LiveParams params;
  params.blend_time_ns = 200'000'000;
  LiveMatcher live(tree, params);
  Prediction p = live.update({arm_at(0.0), kFar, kBox, 0});
  EXPECT_EQ(p.blended.angles_rad, p.handshape.angles_rad);  // the first prediction starts at its tag
  const double from = 0.1, to = 1.5, step = to - from;
  const double omega = kBlend95 / 0.2;
  double last = from, biggest = 0.0;
  core::Nanos t = 0;
  bool reached = false;
  for (int i = 1; i <= 60; ++i) {
    t += kFrameNs;
    p = live.update({arm_at(0.0), kInside, kBox, t});
    ASSERT_EQ(p.clip, "fist");
    const double x = p.blended.angles_rad[0];
    EXPECT_GE(x, last);                                          // monotone
    EXPECT_LE(x, to + 1e-12);                                    // no overshoot
    biggest = std::max(biggest, x - last);
    EXPECT_LE(x - last, omega * step * (kFrameNs * 1e-9) / std::exp(1.0) + 1e-9);  // peak spring rate bound
    if (!reached && t >= params.blend_time_ns) {
      EXPECT_GE((x - from) / step, 0.95);
      reached = true;
    }
    last = x;
  }
  EXPECT_TRUE(reached);
  EXPECT_LT(biggest, 0.2 * step);                                // no pop: never a big jump in one frame
  EXPECT_NEAR(last, to, 1e-3);
}

TEST(LiveMatcher, BlendDependsOnTimeNotOnTheFrameRate) {
  CriticalBlend a(100'000'000), b(100'000'000);
  a.snap({0.0, 2.0});
  b.snap({0.0, 2.0});
  const std::vector<double> target{1.0, -1.0};
  for (int i = 0; i < 12; ++i) a.step(target, 8'000'000);
  for (int i = 0; i < 24; ++i) b.step(target, 4'000'000);
  EXPECT_NEAR(a.values()[0], b.values()[0], 1e-12);
  EXPECT_NEAR(a.values()[1], b.values()[1], 1e-12);
  const std::vector<double> before = a.values();
  a.step({5.0, 5.0}, -1'000'000);  // a sample from the past moves nothing
  a.step({5.0, 5.0}, 0);
  EXPECT_EQ(a.values(), before);
}

TEST(LiveMatcher, ResetStartsAgainAtTheChosenTag) {
  auto tree = tree_of({tag("open", 0.0, 0.9, 0.1), tag("fist", 0.3, 0.05, 1.5)});
  LiveMatcher live(tree);
  live.update({arm_at(0.0), kFar, kBox, 0});
  live.update({arm_at(0.0), kInside, kBox, kFrameNs});
  live.reset();
  const Prediction p = live.update({arm_at(0.0), kInside, kBox, 2 * kFrameNs});
  EXPECT_FALSE(p.switched);
  EXPECT_EQ(p.blended.angles_rad, p.handshape.angles_rad);
}

}  // namespace
}  // namespace graspd::matcher
