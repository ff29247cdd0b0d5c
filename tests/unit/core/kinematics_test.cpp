// Arm forward kinematics: the documented axis conventions, segment lengths, mirroring, and real CMU arm motion.
#include "core/kinematics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "bvh_reader.hpp"

namespace graspd::core {
namespace {

constexpr double kTol = 1e-12;

ArmGeometry geometry() {
  ArmGeometry g;
  g.shoulder_m = {0.18, 0.0, 1.40};
  g.upper_arm_m = 0.30;
  g.forearm_m = 0.25;
  return g;
}

void expect_near(const Vec3& a, const Vec3& b, double tol = kTol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

ArmAngles angles_deg(std::initializer_list<std::pair<ArmAxis, double>> set) {
  ArmAngles a;
  for (const auto& [axis, deg] : set) a[axis] = deg_to_rad(deg);
  return a;
}

TEST(ArmKinematics, NullPoseHangsTheArmStraightDown) {
  for (Hand hand : {Hand::right, Hand::left}) {
    const ArmGeometry g = geometry();
    const ArmPose p = arm_forward_kinematics(g, hand, ArmAngles{});
    expect_near(p.shoulder, g.shoulder_m);
    expect_near(p.elbow, g.shoulder_m - Vec3{0, 0, g.upper_arm_m});
    expect_near(p.wrist, g.shoulder_m - Vec3{0, 0, g.upper_arm_m + g.forearm_m});
    expect_near(p.forearm.distal, {0, 0, -1});
    expect_near(p.forearm.radial, {0, -1, 0});  // thumb forward
    expect_near(p.forearm.palmar, {hand == Hand::right ? -1.0 : 1.0, 0, 0});  // palm toward the midline
  }
}

TEST(ArmKinematics, NullPoseRawValuesGiveZeroAnglesThroughTheChannelMap) {
  ExoCalibration exo;
  exo.channel = {9, 10, 11, 12, 13, 14, 15};
  exo.offset.assign(18, 2048.0);
  exo.gain_deg.assign(18, 0.088);
  exo.offset[12] = 1990.0;
  exo.gain_deg[12] = 0.09;
  std::vector<std::uint16_t> raw(18, 2048);
  raw[12] = 1990;
  raw[3] = 4000;  // unmapped channel: ignored
  for (double r : arm_angles(exo, raw).rad) EXPECT_EQ(r, 0.0);
  raw[12] = 1990 + 1000;
  EXPECT_NEAR(arm_angles(exo, raw)[ArmAxis::elbow_flexion], deg_to_rad(0.09 * 1000.0), kTol);
}

TEST(ArmKinematics, NinetyDegreesOfFlexionPointsTheStraightArmForward) {
  const ArmGeometry g = geometry();
  for (Hand hand : {Hand::right, Hand::left}) {
    const ArmPose p = arm_forward_kinematics(g, hand, angles_deg({{ArmAxis::shoulder_flexion, 90}}));
    expect_near(p.wrist, g.shoulder_m + Vec3{0, -(g.upper_arm_m + g.forearm_m), 0});
  }
}

TEST(ArmKinematics, AbductionRaisesTheArmToItsOwnSide) {
  const ArmGeometry g = geometry();
  const double reach = g.upper_arm_m + g.forearm_m;
  const ArmAngles a = angles_deg({{ArmAxis::shoulder_abduction, 90}});
  expect_near(arm_forward_kinematics(g, Hand::right, a).wrist, g.shoulder_m + Vec3{reach, 0, 0});
  expect_near(arm_forward_kinematics(g, Hand::left, a).wrist, g.shoulder_m + Vec3{-reach, 0, 0});
}

TEST(ArmKinematics, ElbowFlexionBendsTheForearmForwardAndUp) {
  const ArmGeometry g = geometry();
  const ArmPose p90 = arm_forward_kinematics(g, Hand::right, angles_deg({{ArmAxis::elbow_flexion, 90}}));
  expect_near(p90.elbow, g.shoulder_m - Vec3{0, 0, g.upper_arm_m});
  expect_near(p90.wrist, p90.elbow + Vec3{0, -g.forearm_m, 0});
  const ArmPose p45 = arm_forward_kinematics(g, Hand::right, angles_deg({{ArmAxis::elbow_flexion, 45}}));
  const double h = g.forearm_m / std::sqrt(2.0);
  expect_near(p45.wrist, p45.elbow + Vec3{0, -h, -h});
}

TEST(ArmKinematics, InternalRotationSwingsABentForearmTowardTheBody) {
  const ArmGeometry g = geometry();
  const ArmAngles a = angles_deg({{ArmAxis::elbow_flexion, 90}, {ArmAxis::shoulder_rotation, 90}});
  const ArmPose r = arm_forward_kinematics(g, Hand::right, a);
  expect_near(r.wrist, r.elbow + Vec3{-g.forearm_m, 0, 0});
  const ArmPose l = arm_forward_kinematics(g, Hand::left, a);
  expect_near(l.wrist, l.elbow + Vec3{g.forearm_m, 0, 0});
}

TEST(ArmKinematics, PronationTurnsThePalmBackwardWithoutMovingTheWrist) {
  const ArmGeometry g = geometry();
  const ArmPose p = arm_forward_kinematics(g, Hand::right, angles_deg({{ArmAxis::forearm_pronation, 90}}));
  expect_near(p.wrist, g.shoulder_m - Vec3{0, 0, g.upper_arm_m + g.forearm_m});
  expect_near(p.forearm.palmar, {0, 1, 0});
  expect_near(p.forearm.radial, {-1, 0, 0});  // thumb toward the body
}

TEST(ArmKinematics, WristFlexionBendsTheHandTowardThePalmAndDeviationTowardTheThumb) {
  const ArmGeometry g = geometry();
  const ArmPose flex = arm_forward_kinematics(g, Hand::right, angles_deg({{ArmAxis::wrist_flexion, 90}}));
  expect_near(flex.hand.distal, flex.forearm.palmar);
  expect_near(flex.hand.origin, flex.wrist);
  const ArmPose dev = arm_forward_kinematics(g, Hand::right, angles_deg({{ArmAxis::wrist_deviation, 90}}));
  expect_near(dev.hand.distal, dev.forearm.radial);
}

TEST(ArmKinematics, RandomAnglesPreserveSegmentLengthsFramesAndMirrorSymmetry) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  const ArmGeometry g = geometry();
  for (int i = 0; i < 1000; ++i) {
    ArmAngles a;
    for (double& r : a.rad) r = angle(rng);
    const ArmPose r = arm_forward_kinematics(g, Hand::right, a);
    const ArmPose l = arm_forward_kinematics(g, Hand::left, a);
    EXPECT_NEAR(distance(r.shoulder, r.elbow), g.upper_arm_m, 1e-12);
    EXPECT_NEAR(distance(r.elbow, r.wrist), g.forearm_m, 1e-12);
    EXPECT_NEAR(dot(r.forearm.distal, unit_or_zero(r.wrist - r.elbow)), 1.0, 1e-12);
    for (const WristFrame& f : {r.forearm, r.hand, l.forearm, l.hand}) {
      EXPECT_NEAR(norm(f.radial), 1.0, 1e-12);
      EXPECT_NEAR(dot(f.radial, f.palmar), 0.0, 1e-12);
      EXPECT_NEAR(dot(f.palmar, f.distal), 0.0, 1e-12);
    }
    EXPECT_NEAR(dot(cross(r.hand.radial, r.hand.palmar), r.hand.distal), 1.0, 1e-12);   // right-handed
    EXPECT_NEAR(dot(cross(l.hand.radial, l.hand.palmar), l.hand.distal), -1.0, 1e-12);  // mirror image
    const Vec3 dr = r.wrist - g.shoulder_m, dl = l.wrist - g.shoulder_m;
    expect_near(dl, {-dr.x, dr.y, dr.z}, 1e-12);
  }
}

TEST(ArmComponents, AreTheMatchersUnitVectorsAndZeroStaysZero) {
  const Vec3 s{0, 0, 1.4}, e{0.1, 0, 1.1}, w{0, 0, 0.85};
  const ArmComponents c = arm_components(s, e, w, w + Vec3{0, -0.002, 0});
  expect_near(c.velocity, {0, -1, 0});
  expect_near(c.forearm, unit_or_zero(w - e));
  expect_near(c.pole, {1, 0, 0});
  const ArmComponents still = arm_components(s, s - Vec3{0, 0, 0.3}, s - Vec3{0, 0, 0.55}, s - Vec3{0, 0, 0.55});
  EXPECT_EQ(still.velocity, Vec3{});
  EXPECT_EQ(still.pole, Vec3{});  // straight arm: no pole
}

// ---- Real human motion: CMU subject 01 (Debian assimp-testmodels), 120 Hz ----

const char* const kBvhFiles[] = {"/usr/share/assimp/models/BVH/01_01.bvh", "/usr/share/assimp/models/BVH/01_03.bvh"};

// CMU BVH: Y up, units of (1/0.45) inch. Lab: Z up, metres. A proper rotation, so handedness is kept.
constexpr double kCmuToMetres = 0.0254 / 0.45;
Vec3 to_lab(const Vec3& b) { return Vec3{b.x, -b.z, b.y} * kCmuToMetres; }

// Joint angles that put a right arm's elbow and wrist at e and w with the shoulder at s (inverse of the
// documented conventions; rotation is undefined for a straight arm and then left at 0).
ArmAngles inverse_right_arm(const Vec3& s, const Vec3& e, const Vec3& w) {
  ArmAngles q;
  const Vec3 u = unit_or_zero(e - s);
  q[ArmAxis::shoulder_abduction] = std::asin(std::clamp(u.x, -1.0, 1.0));
  q[ArmAxis::shoulder_flexion] = std::atan2(-u.y, -u.z);
  const Mat3 upper = rot_x(-q[ArmAxis::shoulder_flexion]) * rot_y(-q[ArmAxis::shoulder_abduction]);
  const Vec3 v = upper.transposed() * unit_or_zero(w - e);
  q[ArmAxis::elbow_flexion] = std::acos(std::clamp(-v.z, -1.0, 1.0));
  q[ArmAxis::shoulder_rotation] = std::hypot(v.x, v.y) > 1e-9 ? std::atan2(-v.x, -v.y) : 0.0;
  return q;
}

struct ArmTrack {
  std::vector<Vec3> s, e, w;
};

ArmTrack track(const testing::BvhMotion& m, const std::string& side) {
  const int js = m.find(side + "Arm"), je = m.find(side + "ForeArm"), jw = m.find(side + "Hand");
  EXPECT_GE(js, 0);
  EXPECT_GE(je, 0);
  EXPECT_GE(jw, 0);
  ArmTrack t;
  for (std::size_t f = 0; f < m.frames.size(); ++f) {
    const std::vector<Vec3> p = m.positions(f);
    t.s.push_back(to_lab(p[static_cast<std::size_t>(js)]));
    t.e.push_back(to_lab(p[static_cast<std::size_t>(je)]));
    t.w.push_back(to_lab(p[static_cast<std::size_t>(jw)]));
  }
  return t;
}

class CmuMotion : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(GetParam())) {
      GTEST_SKIP() << GetParam() << " missing: install Debian's assimp-testmodels (scripts/setup.sh lists it)";
    }
    auto m = testing::read_bvh(GetParam());
    ASSERT_TRUE(m.ok()) << m.error().message;
    motion_ = std::move(m.value());
    ASSERT_GT(motion_.frames.size(), 1000u);
    EXPECT_NEAR(motion_.frame_time_s, 1.0 / 120.0, 1e-6);
  }
  testing::BvhMotion motion_;
};

TEST_P(CmuMotion, SegmentLengthsStayConstantOverTheWholeClip) {
  for (const char* side : {"Right", "Left"}) {
    const ArmTrack t = track(motion_, side);
    const double upper = distance(t.s[0], t.e[0]), fore = distance(t.e[0], t.w[0]);
    EXPECT_GT(upper, 0.2);
    EXPECT_LT(upper, 0.4);
    for (std::size_t f = 0; f < t.s.size(); ++f) {
      ASSERT_NEAR(distance(t.s[f], t.e[f]), upper, 1e-9) << side << " frame " << f;
      ASSERT_NEAR(distance(t.e[f], t.w[f]), fore, 1e-9) << side << " frame " << f;
    }
  }
}

TEST_P(CmuMotion, ForwardKinematicsReproducesRealArmPositions) {
  for (Hand hand : {Hand::right, Hand::left}) {
    const ArmTrack t = track(motion_, hand == Hand::right ? "Right" : "Left");
    ArmGeometry g;
    g.upper_arm_m = distance(t.s[0], t.e[0]);
    g.forearm_m = distance(t.e[0], t.w[0]);
    for (std::size_t f = 0; f < t.s.size(); ++f) {
      // A left arm is solved as the mirror image of a right arm, then mirrored back by the kinematics.
      auto m = [&](const Vec3& p) { return hand == Hand::right ? p : Vec3{2 * t.s[f].x - p.x, p.y, p.z}; };
      g.shoulder_m = t.s[f];
      const ArmPose p = arm_forward_kinematics(g, hand, inverse_right_arm(t.s[f], m(t.e[f]), m(t.w[f])));
      ASSERT_LT(distance(p.elbow, t.e[f]), 1e-6) << "frame " << f;
      ASSERT_LT(distance(p.wrist, t.w[f]), 1e-6) << "frame " << f;
    }
  }
}

double angle_between(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(dot(a, b), -1.0, 1.0)); }

// Finite and unit on every clip; smoothness only on 01_01, whose markers are clean (01_03 carries marker
// glitches: a median wrist second difference of 3.5 mm a frame and jumps of up to 15 cm).
TEST_P(CmuMotion, ArmComponentsAreFiniteUnitAndSmooth) {
  const bool judge_smoothness = std::string(GetParam()).ends_with("01_01.bvh");
  const ArmTrack t = track(motion_, "Right");
  const double dt = motion_.frame_time_s;
  // A joint direction of a human arm turns well under 2000 °/s; more between two frames is a flip or a jump.
  const double max_turn_rad = deg_to_rad(2000.0 * dt);
  std::vector<ArmComponents> c;
  for (std::size_t f = 0; f + 1 < t.s.size(); ++f) c.push_back(arm_components(t.s[f], t.e[f], t.w[f], t.w[f + 1]));
  std::vector<double> velocity_turn;
  std::size_t checked_pole = 0;
  // Frame 0 of a CMU file is the capture's reference pose, not part of the motion.
  for (std::size_t f = 1; f < c.size(); ++f) {
    for (const Vec3& v : {c[f].velocity, c[f].pole, c[f].forearm}) {
      ASSERT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)) << "frame " << f;
      const double n = norm(v);
      ASSERT_TRUE(n == 0.0 || std::abs(n - 1.0) < 1e-12) << "frame " << f;
    }
    if (f == 1 || !judge_smoothness) continue;
    EXPECT_LT(angle_between(c[f].forearm, c[f - 1].forearm), max_turn_rad) << "frame " << f;
    // The pole's direction is only defined where the elbow is clearly off the shoulder-wrist line (5 cm).
    if (norm(elbow_pole(t.s[f], t.e[f], t.w[f])) > 0.05 && norm(elbow_pole(t.s[f - 1], t.e[f - 1], t.w[f - 1])) > 0.05) {
      ++checked_pole;
      EXPECT_LT(angle_between(c[f].pole, c[f - 1].pole), max_turn_rad) << "frame " << f;
    }
    // Velocity is a one-frame difference of noisy marker data: judge it statistically where the hand moves.
    const double speed0 = distance(t.w[f], t.w[f - 1]) / dt, speed1 = distance(t.w[f + 1], t.w[f]) / dt;
    if (speed0 > 0.5 && speed1 > 0.5) velocity_turn.push_back(angle_between(c[f].velocity, c[f - 1].velocity));
  }
  if (!judge_smoothness) return;
  ASSERT_GT(velocity_turn.size(), c.size() / 20) << "too little fast motion to test velocity smoothness";
  EXPECT_GT(checked_pole, c.size() / 20) << "too little bent-arm motion to test pole smoothness";
  std::sort(velocity_turn.begin(), velocity_turn.end());
  EXPECT_LT(velocity_turn[velocity_turn.size() / 2], deg_to_rad(10.0)) << "median turn of the velocity direction";
  EXPECT_LT(velocity_turn[velocity_turn.size() * 99 / 100], deg_to_rad(60.0)) << "99th percentile";
}

std::string clip_name(const ::testing::TestParamInfo<const char*>& p) {
  std::string stem = std::filesystem::path(p.param).stem().string();
  std::replace(stem.begin(), stem.end(), '_', 'x');
  return "clip" + stem;
}
INSTANTIATE_TEST_SUITE_P(Cmu, CmuMotion, ::testing::ValuesIn(kBvhFiles), clip_name);

}  // namespace
}  // namespace graspd::core
