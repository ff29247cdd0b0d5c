// Arm components and features: the definitions of docs/tags-and-queries.md on hand-checkable arms.
#include <gtest/gtest.h>

#include <cmath>

#include "matcher/tag.hpp"
#include "matcher/tagger.hpp"

namespace graspd::matcher {
namespace {

TEST(ArmComponents, PoleIsTheElbowOffsetFromTheShoulderWristLine) {
  // Shoulder at origin, wrist 0.5 m along x, elbow 0.1 m above the midpoint: the pole is (0, 0, 0.1).
  const ArmPositions p{{0, 0, 0}, {0.25, 0, 0.1}, {0.5, 0, 0}};
  const core::Vec3 pole = pole_vector(p);
  EXPECT_NEAR(pole.x, 0.0, 1e-15);
  EXPECT_NEAR(pole.y, 0.0, 1e-15);
  EXPECT_NEAR(pole.z, 0.1, 1e-15);
}

TEST(ArmComponents, PoleIsPerpendicularToTheShoulderWristLineForAnyArm) {
  const ArmPositions p{{0.1, -0.2, 1.4}, {0.3, 0.05, 1.2}, {0.45, 0.3, 1.3}};
  const core::Vec3 pole = pole_vector(p);
  EXPECT_NEAR(core::dot(pole, p.wrist_m - p.shoulder_m), 0.0, 1e-15);
  EXPECT_GT(core::norm(pole), 0.01);
}

TEST(ArmComponents, VelocityIsNextWristMinusThisWristAndForearmIsWristMinusElbow) {
  const ArmPositions now{{0, 0, 1.4}, {0.1, 0, 1.2}, {0.3, 0.1, 1.1}};
  const ArmPositions next{{0, 0, 1.4}, {0.1, 0, 1.2}, {0.31, 0.12, 1.13}};
  const ArmComponents a = arm_components(now, next);
  EXPECT_NEAR(a.velocity.x, 0.01, 1e-12);
  EXPECT_NEAR(a.velocity.y, 0.02, 1e-12);
  EXPECT_NEAR(a.velocity.z, 0.03, 1e-12);
  EXPECT_EQ(a.forearm, (core::Vec3{0.3 - 0.1, 0.1, 1.1 - 1.2}));
  const ArmComponents live = arm_components_live(now, next);
  EXPECT_EQ(live.velocity, next.wrist_m - now.wrist_m);
  EXPECT_EQ(live.forearm, next.wrist_m - next.elbow_m);
}

TEST(ArmFeature, EachComponentHasUnitLengthAndZeroStaysZero) {
  const ArmComponents a{{0, 0, 0}, {0, 3, 4}, {-2, 0, 0}};
  const ArmFeature f = arm_feature(a);
  EXPECT_EQ(f[0], 0.0);
  EXPECT_EQ(f[1], 0.0);
  EXPECT_EQ(f[2], 0.0);
  EXPECT_DOUBLE_EQ(f[4], 0.6);
  EXPECT_DOUBLE_EQ(f[5], 0.8);
  EXPECT_DOUBLE_EQ(f[6], -1.0);
}

TEST(ArmFeature, WeightsScaleEachComponentsSquaredDistance) {
  const ArmComponents a{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const ArmComponents b{{-1, 0, 0}, {0, 1, 0}, {0, 0, -1}};
  EXPECT_DOUBLE_EQ(feature_distance(arm_feature(a), arm_feature(b)), std::sqrt(4.0 + 4.0));
  const FeatureWeights w{0.25, 1.0, 2.0};
  EXPECT_DOUBLE_EQ(feature_distance(arm_feature(a, w), arm_feature(b, w)), std::sqrt(0.25 * 4.0 + 2.0 * 4.0));
}

TEST(Tagger, TagsEveryIntervalFramesThatHaveANextFrame) {
  ClipFrames clip{"S01-a30-t04", {}};
  for (int i = 0; i < 25; ++i) {
    ClipFrame f;
    f.arm = {{0, 0, 1.4}, {0.1, 0, 1.2}, {0.3 + 0.01 * i, 0, 1.1}};
    f.cf = 1.0 - 0.04 * i;
    f.hand.angles_rad.assign(22, 0.01 * i);
    clip.frames.push_back(f);
  }
  const std::vector<Tag> tags = tag_clip(clip, 10);
  ASSERT_EQ(tags.size(), 3u);  // frames 0, 10, 20 (20 has a next frame)
  for (std::size_t k = 0; k < tags.size(); ++k) {
    const auto i = static_cast<int>(10 * k);
    EXPECT_EQ(tags[k].clip, "S01-a30-t04");
    EXPECT_EQ(tags[k].frame, i);
    EXPECT_DOUBLE_EQ(tags[k].cf, 1.0 - 0.04 * i);
    EXPECT_EQ(tags[k].hand.angles_rad, std::vector<double>(22, 0.01 * i));
    EXPECT_NEAR(tags[k].arm.velocity.x, 0.01, 1e-12);
  }
  EXPECT_EQ(tag_clip(clip, 24).size(), 1u);  // frame 24 is the last: no next frame, no tag
}

TEST(Tagger, AFrameWithoutAnArmOrWhoseNextHasNoneIsNotTagged) {
  std::vector<std::optional<ClipFrame>> frames;
  for (int i = 0; i < 25; ++i) {
    ClipFrame f;
    f.arm = {{0, 0, 1.4}, {0.1, 0, 1.2}, {0.3 + 0.01 * i, 0, 1.1}};
    f.cf = 1.0 - 0.04 * i;
    frames.emplace_back(f);
  }
  frames[10].reset();  // frame 10 stale: no tag at 10
  frames[21].reset();  // frame 20's next is stale: no tag at 20
  const std::vector<Tag> tags = tag_frames("S01-a30-t04", frames, 5);
  std::vector<std::int64_t> at;
  for (const Tag& t : tags) at.push_back(t.frame);
  EXPECT_EQ(at, (std::vector<std::int64_t>{0, 5, 15}));
  EXPECT_NEAR(tags[2].arm.velocity.x, 0.01, 1e-12);
  EXPECT_DOUBLE_EQ(tags[2].cf, 1.0 - 0.04 * 15);
}

}  // namespace
}  // namespace graspd::matcher
