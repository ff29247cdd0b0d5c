// Hand model: flat = 1 / fist = 0, monotone flexion, bounded fingertips, DIP from PIP, wrist attachment.
#include "core/hand_model.hpp"

#include <gtest/gtest.h>

#include <random>

namespace graspd::core {
namespace {

const std::string kFixtures = std::string(GRASPD_SOURCE_DIR) + "/tests/fixtures/subjects/";

Subject subject(const char* name) {
  auto s = load_subject(kFixtures + name);
  EXPECT_TRUE(s.ok()) << s.error().message;
  return s.ok() ? *s : Subject{};
}

std::size_t at(HandSensor s) { return static_cast<std::size_t>(s); }

class HandModelFixture : public ::testing::TestWithParam<const char*> {};

TEST_P(HandModelFixture, FlatHandIsOneAndFistIsZero) {
  const Subject s = subject(GetParam());
  auto m = HandModel::create(s);
  ASSERT_TRUE(m.ok()) << m.error().message;
  const Handshape flat = m->handshape(std::span(s.glove.flat_raw));
  const Handshape fist = m->handshape(std::span(s.glove.fist_raw));
  EXPECT_NEAR(m->convergence_factor(flat), 1.0, 1e-12);
  EXPECT_NEAR(m->convergence_factor(fist), 0.0, 1e-12);
  EXPECT_GT(m->d_flat_m(), m->d_fist_m());
  // The keypoint path (what fusion uses) agrees with the handshape path.
  EXPECT_NEAR(m->convergence_factor(hand_keypoints_local(flat, s.arm.hand_m)), 1.0, 1e-12);
}

TEST_P(HandModelFixture, ConvergenceFactorFallsMonotonicallyFromFlatToFist) {
  const Subject s = subject(GetParam());
  auto m = HandModel::create(s);
  ASSERT_TRUE(m.ok()) << m.error().message;
  double last = 2.0;
  for (int i = 0; i <= 100; ++i) {
    const double t = i / 100.0;
    std::vector<double> raw(s.glove.sensors);
    for (std::size_t k = 0; k < raw.size(); ++k) raw[k] = s.glove.flat_raw[k] + t * (s.glove.fist_raw[k] - s.glove.flat_raw[k]);
    const double cf = m->convergence_factor(m->handshape(std::span<const double>(raw)));
    EXPECT_LT(cf, last) << "step " << i;
    last = cf;
  }
}

std::string subject_name(const ::testing::TestParamInfo<const char*>& p) { return std::string(p.param).substr(0, 3); }
INSTANTIATE_TEST_SUITE_P(Subjects, HandModelFixture, ::testing::Values("S01.toml", "S02.toml"), subject_name);

TEST(HandModel, FlexingAnyOneFingerJointBringsItsTipTowardThePalm) {
  const HandSensor joints[] = {HandSensor::thumb_mcp,  HandSensor::thumb_ip,   HandSensor::index_mcp,
                               HandSensor::index_pip,  HandSensor::middle_mcp, HandSensor::middle_dip,
                               HandSensor::ring_pip,   HandSensor::pinkie_mcp, HandSensor::pinkie_dip};
  for (HandSensor j : joints) {
    double last = 1e9;
    for (int deg = 0; deg <= 90; deg += 5) {
      Handshape h{};
      h[at(j)] = deg_to_rad(deg);
      const double d = mean_fingertip_spread(hand_keypoints_local(h, 0.19));
      EXPECT_LT(d, last) << "sensor " << at(j) << " at " << deg << "°";
      last = d;
    }
  }
}

TEST(HandModel, FlatHandMiddleFingertipIsHandLengthFromTheWristAndNoTipIsFarther) {
  const Handshape flat{};
  const HandKeypoints k = hand_keypoints_local(flat, 0.19);
  EXPECT_NEAR(norm(k.fingertips[2]), 0.19, 1e-12);
  EXPECT_NEAR(k.fingertips[2].z, 0.19, 1e-12);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> flex(-0.5, 2.0), side(-0.6, 0.6);
  for (int i = 0; i < 2000; ++i) {
    Handshape h{};
    for (double& a : h) a = flex(rng);
    for (HandSensor s : {HandSensor::middle_index_abduction, HandSensor::ring_middle_abduction,
                         HandSensor::pinkie_ring_abduction, HandSensor::wrist_yaw, HandSensor::thumb_abduction}) {
      h[at(s)] = side(rng);
    }
    const HandKeypoints r = hand_keypoints_local(h, 0.19);
    for (const Vec3& tip : r.fingertips) ASSERT_LE(norm(tip), 0.19 + 1e-12);
    for (const Vec3& p : r.palm) ASSERT_LE(norm(p), 0.19 * 0.5);
  }
}

TEST(HandModel, EighteenSensorGlovesDeriveEachDipFromItsPip) {
  std::vector<double> a18(18);
  for (std::size_t i = 0; i < 18; ++i) a18[i] = 0.01 * static_cast<double>(i + 1);
  const Handshape h = expand_to_22(a18);
  // 18-sensor order: thumb 0..3, index MCP PIP, middle MCP PIP abd, ring MCP PIP abd, pinkie MCP PIP abd, arch,
  // wrist pitch, yaw.
  EXPECT_EQ(h[at(HandSensor::thumb_rotation)], a18[0]);
  EXPECT_EQ(h[at(HandSensor::index_pip)], a18[5]);
  EXPECT_EQ(h[at(HandSensor::middle_mcp)], a18[6]);
  EXPECT_EQ(h[at(HandSensor::middle_index_abduction)], a18[8]);
  EXPECT_EQ(h[at(HandSensor::pinkie_ring_abduction)], a18[14]);
  EXPECT_EQ(h[at(HandSensor::wrist_yaw)], a18[17]);
  EXPECT_DOUBLE_EQ(h[at(HandSensor::index_dip)], 2.0 / 3.0 * a18[5]);
  EXPECT_DOUBLE_EQ(h[at(HandSensor::middle_dip)], 2.0 / 3.0 * a18[7]);
  EXPECT_DOUBLE_EQ(h[at(HandSensor::ring_dip)], 2.0 / 3.0 * a18[10]);
  EXPECT_DOUBLE_EQ(h[at(HandSensor::pinkie_dip)], 2.0 / 3.0 * a18[13]);
  HandModelOptions half;
  half.dip_from_pip = 0.5;
  EXPECT_DOUBLE_EQ(expand_to_22(a18, half)[at(HandSensor::ring_dip)], 0.5 * a18[10]);
}

TEST(HandModel, WristPitchAndYawRotateTheHandAboutTheWristAndLeaveTheFactorAlone) {
  Handshape h{};
  h[at(HandSensor::wrist_pitch)] = deg_to_rad(90);
  const HandKeypoints pitched = hand_keypoints_local(h, 0.19);
  EXPECT_NEAR(pitched.fingertips[2].y, 0.19, 1e-12);  // flexed toward the palm
  EXPECT_NEAR(pitched.fingertips[2].z, 0.0, 1e-12);
  h[at(HandSensor::wrist_pitch)] = 0.0;
  h[at(HandSensor::wrist_yaw)] = deg_to_rad(90);
  EXPECT_NEAR(hand_keypoints_local(h, 0.19).fingertips[2].x, 0.19, 1e-12);  // radial deviation
  auto m = HandModel::create(subject("S01.toml"));
  ASSERT_TRUE(m.ok());
  Handshape bent{};
  bent[at(HandSensor::index_mcp)] = 0.8;
  const double cf = m->convergence_factor(bent);
  bent[at(HandSensor::wrist_pitch)] = 0.7;
  bent[at(HandSensor::wrist_yaw)] = -0.3;
  EXPECT_NEAR(m->convergence_factor(bent), cf, 1e-12);
}

TEST(HandModel, KeypointsAttachAtTheWristFrameAndMirrorForTheLeftHand) {
  const Subject s = subject("S01.toml");
  const ArmPose right = arm_forward_kinematics(s.arm, Hand::right, ArmAngles{});
  const ArmPose left = arm_forward_kinematics(s.arm, Hand::left, ArmAngles{});
  Handshape h{};
  h[at(HandSensor::index_mcp)] = 0.5;
  h[at(HandSensor::thumb_abduction)] = 0.3;
  const HandKeypoints kr = hand_keypoints(h, s.arm.hand_m, right.forearm);
  const HandKeypoints kl = hand_keypoints(h, s.arm.hand_m, left.forearm);
  EXPECT_NEAR(distance(kr.fingertips[2], right.wrist - Vec3{0, 0, s.arm.hand_m}), 0.0, 1e-12);
  for (std::size_t i = 0; i < kFingers; ++i) {
    const Vec3 dr = kr.fingertips[i] - right.wrist, dl = kl.fingertips[i] - left.wrist;
    EXPECT_NEAR(dl.x, -dr.x, 1e-12);
    EXPECT_NEAR(dl.y, dr.y, 1e-12);
    EXPECT_NEAR(dl.z, dr.z, 1e-12);
  }
  EXPECT_LT(kr.fingertips[0].y, right.wrist.y);  // the thumb is forward (−Y) in the null pose
  EXPECT_LT(kr.fingertips[1].x, right.wrist.x);  // a flexed index moves toward the palm (−X for a right hand)
}

TEST(HandModel, CalibrationPosesThatCannotBeToldApartAreRejectedByKey) {
  Subject s = subject("S01.toml");
  s.glove.fist_raw = s.glove.flat_raw;
  auto m = HandModel::create(s);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().message.find("glove.fist_raw"), std::string::npos) << m.error().message;
}

}  // namespace
}  // namespace graspd::core
