// Imported frames as tags (with context, as `tree build --frames` makes them) and as evaluation clips.
#include <gtest/gtest.h>

#include "matcher/frames_data.hpp"

namespace graspd::matcher {
namespace {

FrameSequence reach(const std::string& id, bool positions) {
  FrameSequence s;
  s.id = id;
  s.subject = "S1";
  s.object_name = "box";
  s.object = {{0.4, 0.0, 0.9}, {0.1, 0.1, 0.2}, 0.0};
  for (int i = 0; i < 5; ++i) {
    FrameRecord f;
    f.sequence = id;
    f.subject = s.subject;
    f.object_name = s.object_name;
    f.object = s.object;
    f.t_ns = i * 10'000'000;
    f.effector_m = {0.4, 0.0, 1.5 - 0.02 * i};  // 2 cm a frame down onto the box's top (z = 1.0)
    if (positions) {
      f.positions = ArmPositions{{0, 0, 1.4}, {0.1, 0, 1.2}, f.effector_m};
    } else {
      f.components = ArmComponents{{0, 0, -1}, {0, 1, 0}, {1, 0, 0}};
    }
    f.hand_rad = {0.1 * i, 0.2};
    f.cf = 1.0 - 0.1 * i;
    s.frames.push_back(f);
  }
  return s;
}

TEST(FramesData, TagsCarryTheirContextAndUseGivenArmComponents) {
  const std::vector<FrameSequence> seqs{reach("r1", true), reach("r2", false)};
  const std::vector<Tag> tags = tags_from_frames(seqs, 2);
  ASSERT_EQ(tags.size(), 4u);  // frames 0 and 2 of each (frame 4 has no next frame)
  EXPECT_EQ(tags[0].clip, "r1");
  EXPECT_EQ(tags[1].frame, 2);
  ASSERT_TRUE(tags[0].context);
  EXPECT_NEAR(tags[0].context->distance_m, 0.5, 1e-12);
  EXPECT_NEAR(tags[0].context->approach_mps, -2.0, 1e-9);  // 2 cm in 10 ms, closing in
  EXPECT_NEAR(tags[0].context->object_size_m, 0.1, 1e-12);
  EXPECT_NEAR(tags[0].arm.velocity.z, -0.02, 1e-12);  // from the positions: w(i+1) − w(i)
  EXPECT_EQ(tags[2].arm.velocity.z, -1.0);            // given directly
  EXPECT_EQ(tags[3].hand.angles_rad, (std::vector<double>{0.2, 0.2}));
}

TEST(FramesData, EvaluationClipsHaveNoHandModelAndRefuseShortSequences) {
  const std::vector<FrameSequence> seqs{reach("r1", true), reach("r2", false)};
  auto d = eval_data_from_frames(seqs);
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->clips.size(), 2u);
  EXPECT_EQ(d->clips[1].frames.size(), 5u);
  EXPECT_TRUE(d->clips[1].frames[0].components.has_value());
  EXPECT_DOUBLE_EQ(d->clips[1].frames[0].arm.wrist_m.z, 1.5);  // the effector stands for the wrist
  ASSERT_EQ(d->subjects.count("S1"), 1u);
  EXPECT_FALSE(d->subjects.at("S1").model.has_value());
  FrameSequence one = reach("short", true);
  one.frames.resize(1);
  auto bad = eval_data_from_frames(std::vector<FrameSequence>{one});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("sequence short"), std::string::npos) << bad.error().message;
}

TEST(PalmFingertips, AreTheSameWhereverAndHoweverTheHandIsHeld) {
  std::array<core::Vec3, kKeypoints> k{{{0.10, 0.02, 0.03}, {0.12, 0.00, 0.05}, {0.13, -0.01, 0.04}, {0.12, -0.03, 0.03},
                                        {0.10, -0.05, 0.02}, {0.0, 0.03, 0.0}, {0.0, -0.03, 0.0}, {0.04, 0.0, 0.01}}};
  const auto local = palm_fingertips(k);
  // Turn the hand 90 degrees about z and move it: the palm-frame fingertips do not change.
  std::array<core::Vec3, kKeypoints> moved;
  for (int i = 0; i < kKeypoints; ++i) moved[i] = core::Vec3{-k[i].y, k[i].x, k[i].z} + core::Vec3{0.5, 0.2, 1.0};
  const auto again = palm_fingertips(moved);
  for (int i = 0; i < 5; ++i) EXPECT_NEAR(core::distance(local[i], again[i]), 0.0, 1e-12) << i;
  // A finger that moves 1 cm moves 1 cm in the palm frame too.
  moved[1] = moved[1] + core::Vec3{0.0, 0.0, 0.01};
  EXPECT_NEAR(core::distance(palm_fingertips(moved)[1], local[1]), 0.01, 1e-12);
}

}  // namespace
}  // namespace graspd::matcher
