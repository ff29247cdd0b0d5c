// Exports of a clip's fused frames: CSV (one row a frame) and BVH (an arm-and-hand skeleton that Blender and
// MotionBuilder open). Pure: frames in, text out.
#pragma once

#include <ostream>
#include <vector>

#include "graspd/v1/clip.pb.h"

namespace graspd::recorder {

// Columns: t_ns, shoulder_x..z, elbow_*, wrist_*, fingertip0_x .. fingertip4_z, palm0_x .. palm2_z,
// hand_rad0..N-1 (N from the first frame), cf, stale (0/1). Positions in metres, lab frame.
void write_csv(std::ostream& out, const std::vector<v1::ClipFrame>& frames);

// BVH, Y up, centimetres (lab (x, y, z) with Z up becomes BVH (x, z, -y)). Hierarchy: Shoulder (root: position
// + ZXY rotation) > Elbow > Wrist (ZXY rotations; offsets are the first frame's segment lengths), and under the
// Wrist the 5 fingertips and 3 palm points as joints with position channels in the wrist's frame (so the hand
// keypoints come out exactly, however the fingers bend). Frame Time is the mean frame interval.
void write_bvh(std::ostream& out, const std::vector<v1::ClipFrame>& frames);

inline constexpr const char* kBvhHandJoints[8] = {"Thumb_tip", "Index_tip", "Middle_tip", "Ring_tip",
                                                  "Little_tip", "Palm_0", "Palm_1", "Palm_2"};

}  // namespace graspd::recorder
