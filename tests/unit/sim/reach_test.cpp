// The reach-and-grasp generator: approach directions, IK accuracy along the path, the aperture profile,
// determinism by seed, and the device values it produces.
#include "drivers/sim/reach.hpp"
#include "drivers/sim/session.hpp"
#include "tests/support/fixture_subject.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace graspd::drivers::sim {
namespace {

using graspd::testing::load_fixture_subject;

ReachTrial make(const core::Subject& s, int angle, std::uint64_t seed = 7, SubjectStyle style = {}) {
  TrialSpec spec;
  spec.angle_deg = angle;
  spec.seed = seed;
  if (s.hand == core::Hand::left) spec.object.center_m.x = -spec.object.center_m.x;
  auto t = ReachTrial::create(s, style, spec);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);
  return std::move(*t);
}

constexpr core::Nanos kStep = 5 * core::kNsPerMs;

TEST(ReachTrial, ApproachDirectionIsRotatedByTheAngleAboutZ) {
  const core::Subject s = load_fixture_subject("S01.toml");
  for (int angle : {0, 30, 60, 90}) {
    const ReachTrial t = make(s, angle);
    const core::Vec3 a = t.approach_direction();
    const double th = core::deg_to_rad(angle);
    EXPECT_NEAR(a.x, -std::sin(th), 1e-12) << angle;  // right hand: 90° comes in from the subject's right
    EXPECT_NEAR(a.y, -std::cos(th), 1e-12) << angle;
    // The grasp pose sits beside the object, on the side the hand comes from.
    const core::Vec3 to_object = t.spec().object.center_m - t.grasp_wrist();
    const core::Vec3 flat = core::unit_or_zero(core::Vec3{to_object.x, to_object.y, 0.0});
    EXPECT_GT(core::dot(flat, a), 0.98) << angle;
    // The last part of the reach moves the wrist in along the approach direction.
    const core::Nanos late = t.reach_start_ns() + (t.reach_end_ns() - t.reach_start_ns()) * 9 / 10;
    const core::Vec3 v = t.planned_wrist(late + kStep) - t.planned_wrist(late);
    EXPECT_GT(core::dot(core::unit_or_zero(core::Vec3{v.x, v.y, 0.0}), a), 0.5) << angle;
  }
  const core::Subject left = load_fixture_subject("S02.toml");
  EXPECT_NEAR(make(left, 90).approach_direction().x, 1.0, 1e-12) << "left hand: mirrored";
}

TEST(ReachTrial, JointAnglesThroughForwardKinematicsReproduceThePlannedPath) {
  for (const char* name : {"S01.toml", "S02.toml"}) {
    const core::Subject s = load_fixture_subject(name);
    for (int angle : {0, 30, 60, 90}) {
      const ReachTrial t = make(s, angle);
      double worst = 0.0, worst_swivel = 0.0;
      for (core::Nanos ts = 0; ts <= t.duration_ns(); ts += kStep) {
        const GroundTruth g = t.at(ts);
        const core::ArmPose p = core::arm_forward_kinematics(s.arm, s.hand, g.arm);
        worst = std::max(worst, core::distance(p.wrist, g.planned_wrist_m));
        worst_swivel = std::max(worst_swivel, std::fabs(t.planned_swivel(ts) - g.swivel_rad));
      }
      EXPECT_LT(worst, 1e-3) << name << " " << angle;
      EXPECT_LT(worst, 1e-5) << name << " " << angle;
      EXPECT_EQ(worst_swivel, 0.0);
      EXPECT_LT(core::distance(t.at(t.reach_end_ns()).pose.wrist, t.grasp_wrist()), 1e-5);
      EXPECT_LT(core::distance(t.at(0).pose.wrist, t.rest_wrist()), 1e-5);
    }
  }
}

TEST(ReachTrial, QuantisedExoskeletonChannelsStayWithinAFewMillimetres) {
  const core::Subject s = load_fixture_subject("S01.toml");
  const ReachTrial t = make(s, 60);
  double worst = 0.0;
  for (core::Nanos ts = 0; ts <= t.duration_ns(); ts += kStep) {
    const GroundTruth g = t.at(ts);
    const std::vector<std::uint16_t> raw = exo_counts(s.exo, g.arm);
    const core::ArmPose p = core::arm_forward_kinematics(s.arm, s.hand, core::arm_angles(s.exo, raw));
    worst = std::max(worst, core::distance(p.wrist, g.pose.wrist));
  }
  // 12-bit channels at ~0.088°/count over a 0.55 m arm: half a count per joint is ~0.4 mm.
  EXPECT_LT(worst, 2e-3);
}

TEST(ReachTrial, ApertureOpensToAPeakAtTwoThirdsOfTheReachThenClosesOntoTheObject) {
  const core::Subject s = load_fixture_subject("S01.toml");
  for (int angle : {0, 30, 60, 90}) {
    const ReachTrial t = make(s, angle);
    const core::Nanos start = t.reach_start_ns(), end = t.reach_end_ns();
    double peak = 0.0;
    core::Nanos peak_at = 0;
    for (core::Nanos ts = start; ts <= end; ts += core::kNsPerMs) {
      const double a = t.at(ts).aperture_m;
      if (a > peak) peak = a, peak_at = ts;
    }
    const double fraction = static_cast<double>(peak_at - start) / static_cast<double>(end - start);
    EXPECT_GE(fraction, 0.55) << angle;
    EXPECT_LE(fraction, 0.75) << angle;
    EXPECT_GT(peak, t.grasp_width_m() + 0.01) << angle;
    // Closed onto the object's width at contact and through the hold, as the hand model measures it.
    const GroundTruth contact = t.at(end);
    const core::Vec3 thumb = contact.keypoints.fingertips[0], index = contact.keypoints.fingertips[1];
    EXPECT_NEAR(core::distance(thumb, index), t.grasp_width_m(), 1e-3) << angle;
    EXPECT_NEAR(contact.aperture_m, t.grasp_width_m(), 1e-6) << angle;  // the aperture table's interpolation
  }
  // At 30° the box's projected width differs from 0°: a 0.06 × 0.10 box.
  TrialSpec spec;
  spec.object.size_m = {0.06, 0.10, 0.12};
  spec.angle_deg = 0;
  auto a0 = ReachTrial::create(s, {}, spec);
  spec.angle_deg = 90;
  auto a90 = ReachTrial::create(s, {}, spec);
  ASSERT_TRUE(a0.ok() && a90.ok());
  EXPECT_NEAR(a0->grasp_width_m(), 0.06, 1e-12);
  EXPECT_NEAR(a90->grasp_width_m(), 0.10, 1e-12);
}

TEST(ReachTrial, ConvergenceFactorFollowsTheHandAndComesFromTheCalibration) {
  const core::Subject s = load_fixture_subject("S01.toml");
  const ReachTrial t = make(s, 0);
  const GroundTruth rest = t.at(0), hold = t.at(t.reach_end_ns() + 50 * core::kNsPerMs);
  double max_cf = 0.0;
  for (core::Nanos ts = t.reach_start_ns(); ts <= t.reach_end_ns(); ts += kStep) max_cf = std::max(max_cf, t.at(ts).cf);
  EXPECT_GT(max_cf, rest.cf) << "the hand opens during the reach";
  EXPECT_GT(max_cf, hold.cf) << "and closes onto the object";
  auto model = core::HandModel::create(s);
  ASSERT_TRUE(model.ok());
  const std::vector<std::uint16_t> counts = glove_counts(hold.glove_raw, s.glove.sensors);
  const double cf_counts = model->convergence_factor(model->handshape(std::span<const std::uint16_t>(counts)));
  EXPECT_NEAR(cf_counts, hold.cf, 0.02) << "8-bit rounding moves cf only a little";
}

TEST(ReachTrial, SameSeedSameMotionOtherSeedOtherMotion) {
  const core::Subject s = load_fixture_subject("S01.toml");
  const ReachTrial a = make(s, 30, 11), b = make(s, 30, 11), c = make(s, 30, 12);
  ASSERT_EQ(a.duration_ns(), b.duration_ns());
  for (core::Nanos ts = 0; ts <= a.duration_ns(); ts += 50 * core::kNsPerMs) {
    const GroundTruth ga = a.at(ts), gb = b.at(ts);
    EXPECT_EQ(ga.arm.rad, gb.arm.rad);
    EXPECT_EQ(ga.glove_raw, gb.glove_raw);
  }
  EXPECT_NE(a.duration_ns(), c.duration_ns());
  EXPECT_GT(core::distance(a.grasp_wrist(), c.grasp_wrist()), 1e-4);
}

TEST(ReachTrial, SubjectStyleSetsSpeed) {
  const core::Subject s = load_fixture_subject("S01.toml");
  SubjectStyle slow;
  slow.reach_s = 1.4;
  SubjectStyle fast;
  fast.reach_s = 0.8;
  const ReachTrial a = make(s, 0, 3, slow), b = make(s, 0, 3, fast);
  EXPECT_NEAR(static_cast<double>(a.reach_end_ns() - a.reach_start_ns()) /
                  static_cast<double>(b.reach_end_ns() - b.reach_start_ns()), 1.4 / 0.8, 1e-6);
}

TEST(ReachTrial, DeviceValuesStayInTheDeviceRanges) {
  const core::Subject s = load_fixture_subject("S02.toml");
  const ReachTrial t = make(s, 90);
  for (core::Nanos ts = 0; ts <= t.duration_ns(); ts += 20 * core::kNsPerMs) {
    const GroundTruth g = t.at(ts);
    for (std::uint16_t v : glove_counts(g.glove_raw, s.glove.sensors)) {
      EXPECT_GE(v, 1);
      EXPECT_LE(v, 255);
    }
    const auto exo = exo_counts(s.exo, g.arm);
    ASSERT_EQ(exo.size(), s.exo.channels());
    for (std::uint16_t v : exo) EXPECT_LE(v, 4095);
  }
}

TEST(ReachTrial, RejectsAnglesOutsideTheProtocolAndUnreachableObjects) {
  const core::Subject s = load_fixture_subject("S01.toml");
  TrialSpec spec;
  spec.angle_deg = 120;
  EXPECT_FALSE(ReachTrial::create(s, {}, spec).ok());
  spec.angle_deg = 0;
  spec.object.center_m = {0.2, -1.5, 1.0};
  auto far = ReachTrial::create(s, {}, spec);
  ASSERT_FALSE(far.ok());
  EXPECT_NE(far.error().message.find("reach"), std::string::npos);
}

}  // namespace
}  // namespace graspd::drivers::sim

namespace graspd::drivers::sim {
namespace {

GroundTruth held(const ReachTrial& t) { return t.at(t.reach_end_ns() + (t.duration_ns() - t.reach_end_ns()) / 8); }

ReachTrial trial_for(const core::Subject& s, const core::Vec3& size, int angle, SubjectStyle style = {}) {
  TrialSpec spec;
  spec.object.size_m = size;
  spec.angle_deg = angle;
  auto t = ReachTrial::create(s, style, spec);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);
  return std::move(*t);
}

TEST(ReachTrial, PowerGraspOfAThinHandleReachesTheInsideBandAndALargeBoxStaysOpen) {
  auto s = core::load_subject(graspd::testing::fixture_subject_path("S01.toml"));
  ASSERT_TRUE(s.ok());
  const std::vector<core::Vec3> sizes = default_object_sizes();
  ASSERT_EQ(sizes.size(), 3u);
  for (int angle : {0, 30, 60, 90}) {
    const ReachTrial handle = trial_for(*s, sizes[0], angle), box = trial_for(*s, sizes[1], angle);
    const ReachTrial large = trial_for(*s, sizes[2], angle);
    const GroundTruth gh = held(handle), gb = held(box), gl = held(large);
    ASSERT_EQ(gh.phase, Phase::hold);
    EXPECT_LT(gh.cf, 0.1) << angle << ": the matcher's inside band";
    EXPECT_GT(gb.cf, gh.cf + 0.2) << angle;
    EXPECT_GT(gl.cf, gb.cf + 0.05) << angle;
    // The fingers close past the thumb–index contact: cf at the hold is below cf at contact.
    EXPECT_LT(gb.cf, box.at(box.reach_end_ns()).cf - 0.1) << angle;
    EXPECT_GE(box.hold_closure(), box.contact_closure()) << angle;
  }
}

TEST(ReachTrial, ThePowerGraspFingertipsRestOnTheObjectSurface) {
  auto s = core::load_subject(graspd::testing::fixture_subject_path("S01.toml"));
  ASSERT_TRUE(s.ok());
  auto hand = GraspHand::create(*s);
  ASSERT_TRUE(hand.ok());
  for (double depth : {0.06, 0.08, 0.10}) {
    const double c = hand->power_closure(depth);
    ASSERT_LT(c, 1.0) << depth;
    const core::HandKeypoints k = core::hand_keypoints_local(hand->handshape_at(c), hand->model().hand_m());
    const double tissue = GraspHand::kTissue * hand->model().hand_m();
    const double axis_y = tissue + depth / 2, axis_z = (k.palm[0].z + k.palm[1].z) / 2;
    double mean = 0.0;
    for (std::size_t f = 1; f < core::kFingers; ++f) {
      mean += std::hypot(k.fingertips[f].y - axis_y, k.fingertips[f].z - axis_z) / 4;
    }
    EXPECT_NEAR(mean, depth / 2 + tissue, 1e-4) << depth;
    EXPECT_LT(hand->power_closure(depth + 0.01), c) << "a thicker object: a more open hand";
  }
  EXPECT_EQ(hand->power_closure(0.01), 1.0) << "thinner than a fist's channel: a full fist";
}

TEST(ReachTrial, EnclosingTakesTheStylesTimeAndAPinchKeepsTheContactClosure) {
  auto s = core::load_subject(graspd::testing::fixture_subject_path("S01.toml"));
  ASSERT_TRUE(s.ok());
  SubjectStyle pinch;
  pinch.enclose_s = 0.0;
  const ReachTrial p = trial_for(*s, {0.06, 0.06, 0.12}, 0, pinch);
  EXPECT_NEAR(held(p).aperture_m, p.grasp_width_m(), 1e-6) << "a pinch holds thumb and index on the object";
  EXPECT_EQ(p.hold_closure(), p.contact_closure());
  SubjectStyle power;
  power.enclose_s = 0.15;
  const ReachTrial w = trial_for(*s, {0.06, 0.06, 0.12}, 0, power);
  const core::Nanos end = w.reach_end_ns();
  EXPECT_NEAR(w.at(end + 150 * core::kNsPerMs).closure, w.hold_closure(), 1e-9);
  EXPECT_GT(w.at(end + 75 * core::kNsPerMs).closure, w.contact_closure());
  EXPECT_LT(w.at(end + 75 * core::kNsPerMs).closure, w.hold_closure());
  EXPECT_EQ(w.at(0).enclose, 0.0) << "the hand is relaxed at rest";
  double last = 2.0;
  for (core::Nanos t = end; t <= end + 150 * core::kNsPerMs; t += 10 * core::kNsPerMs) {
    EXPECT_LE(w.at(t).cf, last + 1e-12) << "cf falls while the fingers wrap";
    last = w.at(t).cf;
  }
}

}  // namespace
}  // namespace graspd::drivers::sim
