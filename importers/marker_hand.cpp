// The palm-plane hand model of marker_hand.hpp.
#include "importers/marker_hand.hpp"

#include <algorithm>
#include <cmath>

namespace graspd::importers {

const std::array<std::string, kMarkerHandAngles>& marker_hand_joint_names() {
  static const std::array<std::string, kMarkerHandAngles> names = {
      "thumb_flexion", "thumb_bend",   "index_flexion", "index_bend",     "middle_flexion",
      "middle_bend",   "ring_flexion", "ring_bend",     "little_flexion", "little_bend"};
  return names;
}

std::array<double, kMarkerHandAngles> marker_hand_angles(const MarkerHand& h) {
  const core::Vec3 n = core::unit_or_zero(core::cross(h.back[1] - h.back[0], h.back[2] - h.back[0]));
  const core::Vec3 c = (h.back[0] + h.back[1] + h.back[2]) * (1.0 / 3.0);
  std::array<double, kMarkerHandAngles> out{};
  for (std::size_t f = 0; f < kMarkerFingers; ++f) {
    const core::Vec3 u1 = core::unit_or_zero(h.middles[f] - c);
    const core::Vec3 u2 = core::unit_or_zero(h.tips[f] - h.middles[f]);
    out[2 * f] = std::asin(std::clamp(core::dot(u1, n), -1.0, 1.0));
    out[2 * f + 1] = std::atan2(core::norm(core::cross(u1, u2)), core::dot(u1, u2));
  }
  return out;
}

std::array<core::Vec3, matcher::kKeypoints> marker_hand_keypoints(const MarkerHand& h) {
  std::array<core::Vec3, matcher::kKeypoints> k;
  for (std::size_t f = 0; f < kMarkerFingers; ++f) k[f] = h.tips[f];
  for (std::size_t i = 0; i < 3; ++i) k[kMarkerFingers + i] = h.back[i];
  return k;
}

}  // namespace graspd::importers
