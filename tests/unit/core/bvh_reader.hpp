// A small BVH (Biovision hierarchy) reader for tests: skeleton, motion frames, and joint positions per frame.
#pragma once

#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "core/result.hpp"
#include "core/rotation.hpp"

namespace graspd::testing {

enum class BvhChannel { xpos, ypos, zpos, xrot, yrot, zrot };

struct BvhJoint {
  std::string name;
  int parent = -1;  // index into joints, -1 for the root
  core::Vec3 offset;
  std::vector<BvhChannel> channels;
  std::size_t first_channel = 0;  // column of its first channel in a frame row
};

struct BvhMotion {
  std::vector<BvhJoint> joints;  // End Sites are kept as joints named "<parent>/end" with no channels
  double frame_time_s = 0.0;
  std::vector<std::vector<double>> frames;

  int find(const std::string& name) const;
  // Global position of every joint in frame f, in the file's own frame and units.
  std::vector<core::Vec3> positions(std::size_t f) const;
};

core::Result<BvhMotion> read_bvh(const std::string& path);

}  // namespace graspd::testing
