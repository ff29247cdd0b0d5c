// BVH motion files: the HIERARCHY (joints with offsets, channels and end sites) and the MOTION table, and forward
// kinematics to joint positions. Rotation channels compose in the order they are listed (e.g. "Zrotation
// Yrotation Xrotation" is R = Rz · Ry · Rx acting on column vectors), after the joint's offset plus any position
// channels; angles are in degrees in the file. Errors name the source and the line.
#pragma once

#include <cstddef>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry.hpp"
#include "core/result.hpp"
#include "core/rotation.hpp"

namespace graspd::importers {

enum class BvhChannel { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

struct BvhJoint {
  std::string name;
  int parent = -1;    // index into BvhSkeleton::joints, −1 for the root
  core::Vec3 offset;  // from the parent, file units
  std::vector<BvhChannel> channels;
  std::size_t first_channel = 0;       // where its values start in a motion row
  std::optional<core::Vec3> end_site;  // offset of its End Site, file units
  std::vector<int> children;
};

struct BvhSkeleton {
  std::string source;
  std::vector<BvhJoint> joints;  // parents before children (file order)
  std::size_t channel_count = 0;
  double frame_time_s = 0.0;
  std::vector<std::vector<double>> motion;  // one row of channel_count values per frame
  std::optional<std::size_t> index_of(std::string_view name) const;
};

// World transform of every joint in one frame, in file units and axes.
struct BvhPose {
  std::vector<core::Mat3> rotation;  // world rotation of each joint's frame
  std::vector<core::Vec3> position;  // world position of each joint
  std::vector<core::Mat3> local;     // each joint's own rotation channels, relative to its parent
  core::Vec3 end_site(const BvhSkeleton& s, std::size_t joint) const;  // world; the joint itself when it has none
};

core::Result<BvhSkeleton> parse_bvh(std::istream& in, const std::string& source);
core::Result<BvhSkeleton> read_bvh(const std::string& path);

BvhPose bvh_pose(const BvhSkeleton& s, std::size_t frame);

// The signed angle of rotation r about the unit axis (its twist, from a swing–twist split), in (−π, π].
double twist_angle(const core::Mat3& r, const core::Vec3& axis);

}  // namespace graspd::importers
