// The evaluation's wrist pose: the hand-model frame of a recorded frame, recovered from its recorded keypoints
// and joint angles (a least-squares rigid fit, Horn's quaternion method), so predicted angles can be placed where
// the recorded hand was. Pure.
#pragma once

#include <array>
#include <span>

#include "core/geometry.hpp"
#include "core/hand_model.hpp"
#include "core/kinematics.hpp"
#include "matcher/tag.hpp"

namespace graspd::matcher {

struct FittedWrist {
  core::WristFrame frame;  // lab-frame origin and (radial, palmar, distal) axes
  double rms_m = 0.0;      // root-mean-square residual of the fit over the keypoints
};

// The frame F minimising Σ‖F·local_i − lab_i‖² over rotations (a mirror image for a left hand, whose frame is
// left-handed) and translations. `local` in hand coordinates, `lab` in the lab frame, same order.
FittedWrist fit_wrist_frame(std::span<const core::Vec3> local, std::span<const core::Vec3> lab, core::Hand hand);

// The recorded frame's wrist: local keypoints of `angles` (18 or 22 glove angles) for a hand of length hand_m,
// fitted to the recorded lab keypoints (5 fingertips, then 3 palm points).
FittedWrist fit_recorded_wrist(std::span<const double> angles_rad, const std::array<core::Vec3, kKeypoints>& lab,
                               double hand_m, core::Hand hand);

}  // namespace graspd::matcher
