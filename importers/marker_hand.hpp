// Hand angles from markers (importers/README.md "Hand model from markers"): the back of the hand gives a palm
// plane, and each finger's middle and tip markers give two angles against it.
//
// n = unit((b1 − b0) × (b2 − b0)) is the palmar normal of the back-of-hand markers b0, b1, b2 (the marker map
// lists them in that order), c their centroid. For each finger with middle marker m and tip marker t:
//   <finger>_flexion = asin(unit(m − c) · n): the elevation of the middle marker out of the palm plane, seen from
//                      c; + toward the palm, 0 in the plane, in [−π/2, π/2];
//   <finger>_bend    = the angle between m − c and t − m: 0 = the finger straight on from the palm, in [0, π].
// Ten angles, thumb → little, flexion before bend (marker_hand_joint_names()).
#pragma once

#include <array>
#include <cstddef>
#include <string>

#include "core/geometry.hpp"
#include "matcher/tag.hpp"

namespace graspd::importers {

inline constexpr std::size_t kMarkerFingers = 5;  // thumb, index, middle, ring, little
inline constexpr std::size_t kMarkerHandAngles = 2 * kMarkerFingers;

struct MarkerHand {
  std::array<core::Vec3, 3> back;                  // b0, b1, b2: (b1 − b0) × (b2 − b0) points out of the palm
  std::array<core::Vec3, kMarkerFingers> middles;  // thumb → little
  std::array<core::Vec3, kMarkerFingers> tips;
};

const std::array<std::string, kMarkerHandAngles>& marker_hand_joint_names();

// Radians, in marker_hand_joint_names() order.
std::array<double, kMarkerHandAngles> marker_hand_angles(const MarkerHand& h);

// matcher::kKeypoints order: the 5 fingertips, then the 3 back-of-hand markers as the palm points.
std::array<core::Vec3, matcher::kKeypoints> marker_hand_keypoints(const MarkerHand& h);

}  // namespace graspd::importers
