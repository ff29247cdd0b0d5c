// The BVH reader and importer. A BVH file the test writes itself (tests/support/synthetic_bvh.hpp: a right arm whose
// hand has five three-joint fingers, reaching three times toward an object while the fingers close by known angles)
// comes back with those angles, the known wrist path and fingertips, and its three reaches. Debian's CMU files
// (assimp-testmodels) give real arm motion through the same forward kinematics, and are refused for import: they have
// no finger joints.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include "importers/bvh_import.hpp"
#include "tests/support/synthetic_bvh.hpp"

namespace graspd::importers {
namespace {

using graspd::testing::finger_deg;
using graspd::testing::kFingers;
using graspd::testing::kFingerX;
using graspd::testing::motion;
using graspd::testing::Motion;
using graspd::testing::synthetic_bvh;
using graspd::testing::synthetic_map;

const std::string kCmu = "/usr/share/assimp/models/BVH/";

std::string scratch(const std::string& name) {
  return std::string(GRASPD_BINARY_DIR) + "/bvh-test-" + std::to_string(::getpid()) + "-" + name;
}

TEST(Bvh, ParsesTheHierarchyAndMotionAndNamesTheLineOfAnError) {
  std::istringstream in(synthetic_bvh(motion(1)));
  auto s = parse_bvh(in, "syn.bvh");
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(s->joints.size(), 4u + 15u);
  EXPECT_EQ(s->channel_count, 6u + 3u * 18u);
  EXPECT_EQ(s->motion.size(), 410u);
  EXPECT_DOUBLE_EQ(s->frame_time_s, 0.01);
  ASSERT_TRUE(s->joints[*s->index_of("RIndex3")].end_site);
  std::string bad = synthetic_bvh(motion(1));
  bad.replace(bad.find("OFFSET 0 -30 0"), 14, "OFFSET 0 -30 q");
  std::istringstream in2(bad);
  auto e = parse_bvh(in2, "syn.bvh");
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message.find("syn.bvh line 12: expected a number (OFFSET z), got \"q\""), std::string::npos)
      << e.error().message;
  std::string short_motion = synthetic_bvh(motion(1));
  short_motion.resize(short_motion.size() - 200);
  std::istringstream in3(short_motion);
  auto e3 = parse_bvh(in3, "syn.bvh");
  ASSERT_FALSE(e3);
  EXPECT_NE(e3.error().message.find("MOTION: Frames says 410 frames"), std::string::npos) << e3.error().message;
}

TEST(Bvh, TwistAngleReadsARotationAboutItsAxis) {
  for (double a : {-2.5, -0.4, 0.0, 0.3, 1.2, 3.0}) {
    EXPECT_NEAR(twist_angle(core::rot_x(a), {1, 0, 0}), a, 1e-12) << a;
    EXPECT_NEAR(twist_angle(core::rot_z(a), {0, 0, 1}), a, 1e-12) << a;
    EXPECT_NEAR(twist_angle(core::rot_y(a), {0, -1, 0}), -a, 1e-12) << a;
    EXPECT_NEAR(twist_angle(core::rot_x(a) * core::rot_y(0.2), {1, 0, 0}), a, 0.02) << "a small swing barely moves it";
  }
}

TEST(BvhImport, JointMapErrorsNameTheKey) {
  const std::string path = scratch("bad.toml");
  const auto error_of = [&](const std::string& text) {
    std::ofstream(path) << text;
    auto r = read_joint_map(path);
    std::remove(path.c_str());
    return r ? std::string("(no error)") : r.error().message;
  };
  std::string no_centre = synthetic_map();
  no_centre.erase(no_centre.find("center_m"), no_centre.find("size_m") - no_centre.find("center_m"));
  EXPECT_NE(error_of(no_centre).find(": object.center_m: missing key"), std::string::npos) << error_of(no_centre);
  EXPECT_NE(error_of(synthetic_map() + "[segment]\nenter_fraction = 1.5\n").find("segment.enter_fraction: expected"),
            std::string::npos);
  std::string axis = synthetic_map();
  axis.replace(axis.find("flexion_axis = \"x\""), 18, "flexion_axis = \"w\"");
  EXPECT_NE(error_of(axis).find("hand.flexion_axis: expected"), std::string::npos) << error_of(axis);
  std::string up = synthetic_map();
  up.replace(up.find("up = \"y\""), 8, "up = \"x\"");
  EXPECT_NE(error_of(up).find("take.up: expected \"y\" or \"z\""), std::string::npos) << error_of(up);
  auto good = [&] {
    std::ofstream(path) << synthetic_map();
    auto r = read_joint_map(path);
    std::remove(path.c_str());
    return r;
  }();
  ASSERT_TRUE(good) << good.error().message;
  EXPECT_EQ(good->palm[0], "RIndex1") << "palm defaults to the index and little knuckles and the wrist";
  EXPECT_EQ(good->palm[1], "RLittle1");
  EXPECT_EQ(good->palm[2], "RightHand");
}

TEST(BvhImport, ASyntheticHandComesBackWithItsKnownAnglesPathTipsAndReaches) {
  const Motion m = motion(3);
  const std::string bvh = scratch("syn.bvh"), map = scratch("syn.toml");
  std::ofstream(bvh) << synthetic_bvh(m);
  std::ofstream(map) << synthetic_map();
  auto r = import_bvh_files(bvh, map);
  std::remove(bvh.c_str());
  std::remove(map.c_str());
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->sequences.size(), 3u);
  ASSERT_EQ(r->sequences[0].joint_names.size(), 15u);
  EXPECT_EQ(r->sequences[0].joint_names[3], "RIndex1");
  EXPECT_EQ(r->sequences[1].id, "syn-r02");
  std::size_t checked = 0;
  for (const matcher::FrameSequence& s : r->sequences) {
    double closest = 1e9;
    for (const matcher::FrameRecord& f : s.frames) {
      const auto frame = static_cast<std::size_t>(std::llround(static_cast<double>(f.t_ns) / 1e7));
      const double c = m.closure[frame];
      ASSERT_EQ(f.hand_rad.size(), 15u);
      for (std::size_t g = 0; g < 5; ++g) {
        for (std::size_t j = 0; j < 3; ++j) {
          ASSERT_NEAR(f.hand_rad[3 * g + j], finger_deg(g, j, c) * std::numbers::pi / 180.0, 1e-7) << frame;
        }
      }
      // Lab frame (Z up): the shoulder at (−0.2, 0.3c, 1.4), the arm hanging straight down to the wrist.
      ASSERT_TRUE(f.positions);
      EXPECT_NEAR(f.positions->shoulder_m.z, 1.40, 1e-9);
      EXPECT_NEAR(f.positions->wrist_m.x, -0.20, 1e-9);
      EXPECT_NEAR(f.positions->wrist_m.y, 0.30 * c, 1e-7);
      EXPECT_NEAR(f.positions->wrist_m.z, 0.85, 1e-9);
      EXPECT_NEAR(f.positions->elbow_m.z, 1.10, 1e-9);
      ASSERT_TRUE(f.keypoints_m);
      // Each finger bends about the file's X axis (lab −X after Y up → Z up): from its knuckle 8 cm below the
      // hand, bones of 4, 3 and 2 cm at the summed angles of the joints before them.
      for (std::size_t g = 0; g < 5; ++g) {
        double across = 0.0, down = 8.0, theta = 0.0;
        const double bone[3] = {4.0, 3.0, 2.0};
        for (std::size_t j = 0; j < 3; ++j) {
          theta += finger_deg(g, j, c) * std::numbers::pi / 180.0;
          across += bone[j] * std::sin(theta);
          down += bone[j] * std::cos(theta);
        }
        const core::Vec3 tip = (*f.keypoints_m)[g];
        ASSERT_NEAR(tip.x, -0.20 + kFingerX[g] / 100.0, 1e-9) << frame;
        ASSERT_NEAR(tip.y, 0.30 * c + across / 100.0, 1e-7) << frame;
        ASSERT_NEAR(tip.z, 0.85 - down / 100.0, 1e-7) << frame;
      }
      ++checked;
      closest = std::min(closest, core::distance(f.effector_m, s.object.center_m));
    }
    EXPECT_NEAR(closest, 0.15, 1e-6) << s.id << " reaches its closest approach";
  }
  EXPECT_GT(checked, 0u);
}

TEST(BvhImport, CmuFilesGiveRealArmMotionButNoHandSoImportRefusesThem) {
  for (const char* name : {"01_01.bvh", "01_03.bvh"}) {
    auto s = read_bvh(kCmu + name);
    ASSERT_TRUE(s) << s.error().message;
    const std::size_t arm = *s->index_of("RightArm"), fore = *s->index_of("RightForeArm"),
                      hand = *s->index_of("RightHand");
    const double upper = core::norm(s->joints[fore].offset), lower = core::norm(s->joints[hand].offset);
    double travel = 0.0;
    core::Vec3 previous = bvh_pose(*s, 0).position[hand];
    for (std::size_t i = 0; i < s->motion.size(); i += 10) {
      const BvhPose p = bvh_pose(*s, i);
      ASSERT_NEAR(core::distance(p.position[arm], p.position[fore]), upper, 1e-9) << name << " frame " << i;
      ASSERT_NEAR(core::distance(p.position[fore], p.position[hand]), lower, 1e-9) << name << " frame " << i;
      travel += core::distance(p.position[hand], previous);
      previous = p.position[hand];
    }
    EXPECT_GT(travel, 10.0 * (upper + lower)) << name << ": the wrist moves over the take";
  }
  const std::string map = scratch("cmu.toml");
  std::string text = synthetic_map();
  for (const char* f : kFingers) {
    for (int j = 1; j <= 3; ++j) {
      const std::string from = std::string("\"R") + f + std::to_string(j) + "\"";
      text.replace(text.find(from), from.size(), "\"R" + std::string(f) + "Finger" + std::to_string(j) + "\"");
    }
  }
  std::ofstream(map) << text;
  auto r = import_bvh_files(kCmu + "01_01.bvh", map);
  std::remove(map.c_str());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("hand.thumb: \"RThumbFinger1\" is not a joint of the file"), std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find("the joints under RightHand are: RightFingerBase, RThumb"), std::string::npos)
      << r.error().message;
}

}  // namespace
}  // namespace graspd::importers
