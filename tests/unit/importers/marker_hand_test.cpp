// The marker hand model on synthetic hands whose angles are known: each finger built with a given flexion out of
// the palm plane and a given bend, then the whole hand rotated and moved; the model reads the angles back.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/rotation.hpp"
#include "importers/marker_hand.hpp"

namespace graspd::importers {
namespace {

// A hand in its own frame: the palm plane z = 0, palmar = +z, fingers along +y. Finger f starts from the
// centroid's direction d_f in the plane; its middle marker is at flexion a out of the plane, the tip bends by b
// further toward the palm in the same plane.
MarkerHand synthetic_hand(const std::array<double, kMarkerHandAngles>& angles, const core::Mat3& r,
                          const core::Vec3& at) {
  MarkerHand h;
  // Back markers: b0, b1, b2 with (b1 − b0) × (b2 − b0) along +z; centroid at the origin.
  h.back = {core::Vec3{0.0, 0.04, 0.0}, core::Vec3{-0.03, -0.02, 0.0}, core::Vec3{0.03, -0.02, 0.0}};
  const double spread[kMarkerFingers] = {0.9, 0.25, 0.0, -0.2, -0.4};  // radians about +z from +y
  for (std::size_t f = 0; f < kMarkerFingers; ++f) {
    const double a = angles[2 * f], b = angles[2 * f + 1];
    const core::Vec3 d{-std::sin(spread[f]), std::cos(spread[f]), 0.0};
    const core::Vec3 z{0, 0, 1};
    const core::Vec3 u1 = d * std::cos(a) + z * std::sin(a);
    const core::Vec3 u2 = d * std::cos(a + b) + z * std::sin(a + b);
    h.middles[f] = u1 * 0.08;
    h.tips[f] = h.middles[f] + u2 * 0.035;
  }
  const auto place = [&](core::Vec3& p) { p = r * p + at; };
  for (auto& p : h.back) place(p);
  for (auto& p : h.middles) place(p);
  for (auto& p : h.tips) place(p);
  return h;
}

TEST(MarkerHand, ReadsBackTheFlexionAndBendOfEveryFingerInAnyPose) {
  const std::array<double, kMarkerHandAngles> truth = {0.3, 0.2, 0.0, 0.0, 0.5, 0.7, -0.2, 1.1, 0.9, 1.4};
  for (const core::Mat3& r :
       {core::Mat3{}, core::rot_x(0.7) * core::rot_z(-1.9), core::rot_y(2.5) * core::rot_x(-0.4)}) {
    const MarkerHand h = synthetic_hand(truth, r, {0.4, -0.2, 1.1});
    const auto got = marker_hand_angles(h);
    for (std::size_t i = 0; i < kMarkerHandAngles; ++i) {
      EXPECT_NEAR(got[i], truth[i], 1e-9) << marker_hand_joint_names()[i];
    }
  }
}

TEST(MarkerHand, FlexionIsPositiveTowardThePalmAndTheMarkerOrderSetsThatSide) {
  std::array<double, kMarkerHandAngles> truth{};
  truth[2] = 0.4;
  MarkerHand h = synthetic_hand(truth, {}, {});
  EXPECT_NEAR(marker_hand_angles(h)[2], 0.4, 1e-9);
  std::swap(h.back[1], h.back[2]);  // the other order: the normal points out of the back of the hand
  EXPECT_NEAR(marker_hand_angles(h)[2], -0.4, 1e-9);
}

TEST(MarkerHand, KeypointsAreTheTipsThenTheBackOfHandMarkers) {
  const MarkerHand h = synthetic_hand({}, {}, {1, 2, 3});
  const auto k = marker_hand_keypoints(h);
  for (std::size_t f = 0; f < kMarkerFingers; ++f) EXPECT_EQ(k[f], h.tips[f]);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(k[5 + i], h.back[i]);
  EXPECT_EQ(marker_hand_joint_names()[0], "thumb_flexion");
  EXPECT_EQ(marker_hand_joint_names()[9], "little_bend");
}

}  // namespace
}  // namespace graspd::importers
