// IK on core's forward kinematics: the solved angles, run back through FK, put the wrist where asked.
#include "drivers/sim/arm_ik.hpp"

#include <gtest/gtest.h>

#include "core/subject.hpp"
#include "tests/support/fixture_subject.hpp"

namespace graspd::drivers::sim {
namespace {

using graspd::testing::load_fixture_subject;

core::ArmAngles angles(double flex, double abd, double rot, double elbow) {
  core::ArmAngles q;
  q[core::ArmAxis::shoulder_flexion] = core::deg_to_rad(flex);
  q[core::ArmAxis::shoulder_abduction] = core::deg_to_rad(abd);
  q[core::ArmAxis::shoulder_rotation] = core::deg_to_rad(rot);
  q[core::ArmAxis::elbow_flexion] = core::deg_to_rad(elbow);
  return q;
}

// Targets made by FK from known angles are reachable; IK from a different seed must find a pose with the same
// wrist and swivel.
void expect_round_trip(const core::Subject& s, const core::ArmAngles& truth, const core::ArmAngles& seed) {
  const core::ArmPose p = core::arm_forward_kinematics(s.arm, s.hand, truth);
  const double swivel = swivel_angle(p, s.hand);
  const IkResult r = solve_arm_ik(s.arm, s.hand, p.wrist, swivel, seed);
  const core::ArmPose back = core::arm_forward_kinematics(s.arm, s.hand, r.angles);
  EXPECT_LT(core::distance(back.wrist, p.wrist), 1e-3);
  EXPECT_LT(core::distance(back.wrist, p.wrist), 1e-6) << "tighter than the 1 mm requirement";
  EXPECT_NEAR(swivel_angle(back, s.hand), swivel, 1e-5);
  EXPECT_LT(core::distance(back.elbow, p.elbow), 1e-4) << "wrist and swivel fix the elbow";
}

TEST(ArmIk, ReachesFkTargetsThroughForwardKinematicsRightArm) {
  const core::Subject s = load_fixture_subject("S01.toml");
  const core::ArmAngles seed = angles(8, 6, 10, 35);
  expect_round_trip(s, angles(40, 10, 15, 60), seed);
  expect_round_trip(s, angles(55, 25, 5, 45), seed);
  expect_round_trip(s, angles(30, 40, 30, 80), seed);
  expect_round_trip(s, angles(20, 5, -10, 50), seed);
}

TEST(ArmIk, ReachesFkTargetsThroughForwardKinematicsLeftArm) {
  const core::Subject s = load_fixture_subject("S02.toml");
  const core::ArmAngles seed = angles(8, 6, 10, 35);
  expect_round_trip(s, angles(40, 10, 15, 60), seed);
  expect_round_trip(s, angles(30, 40, 30, 80), seed);
}

TEST(ArmIk, SwivelMovesTheElbowOutwardAndKeepsTheWrist) {
  const core::Subject s = load_fixture_subject("S01.toml");
  const core::ArmPose p = core::arm_forward_kinematics(s.arm, s.hand, angles(45, 10, 10, 70));
  const double sw = swivel_angle(p, s.hand);
  const IkResult out = solve_arm_ik(s.arm, s.hand, p.wrist, sw + 0.4, angles(45, 10, 10, 70));
  const core::ArmPose q = core::arm_forward_kinematics(s.arm, s.hand, out.angles);
  EXPECT_LT(core::distance(q.wrist, p.wrist), 1e-6);
  EXPECT_GT(q.elbow.x, p.elbow.x + 0.01) << "positive swivel = elbow away from the body (+X, right arm)";
}

}  // namespace
}  // namespace graspd::drivers::sim
