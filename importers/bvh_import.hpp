// BVH take + TOML joint map → frames interchange sequences (importers/README.md "BVH"). The arm joints give
// shoulder, elbow and wrist; each finger's joint chain gives one angle per joint (its rotation's twist about the
// map's flexion axis) and its fingertip (the chain's End Site). A file without per-finger joints is refused.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "importers/bvh.hpp"
#include "importers/import_common.hpp"

namespace graspd::importers {

struct JointMap {
  std::string take, subject;
  double unit_m = 0.01;                             // [take] unit_m: metres per BVH length unit
  bool y_up = true;                                 // [take] up = "y" | "z": the file's up axis (the lab is Z up)
  std::string shoulder, elbow, wrist;               // [arm]
  std::array<std::vector<std::string>, 5> fingers;  // [hand] thumb, index, middle, ring, little: joint chains
  std::array<std::string, 3> palm;                  // [hand] palm: 3 joints as the palm keypoints
  core::Vec3 flexion_axis{1, 0, 0};                 // [hand] flexion_axis: "x" | "y" | "z" | "-x" ... (local)
  std::optional<SpreadCalibration> spread;          // [hand] flat_spread_m / fist_spread_m
  std::string object_name;                          // [object]
  matcher::ObjectBox object;                        // [object] center_m, size_m, margin_m (lab frame)
  SegmentParams segment;
};

core::Result<JointMap> read_joint_map(const std::string& path);

// The BVH file's point in the lab frame, metres.
core::Vec3 bvh_to_lab(const core::Vec3& p, const JointMap& map);

core::Result<ImportResult> import_bvh(const BvhSkeleton& skeleton, const JointMap& map);
core::Result<ImportResult> import_bvh_files(const std::string& bvh_path, const std::string& map_path);

}  // namespace graspd::importers
