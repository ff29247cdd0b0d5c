// Qualisys TSV take + TOML marker map → frames interchange sequences (importers/README.md has the map's keys,
// the hand model, gap handling and segmentation).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "importers/import_common.hpp"
#include "importers/qualisys_tsv.hpp"

namespace graspd::importers {

enum class ObjectLayout {
  centroid,           // the object's centre is its markers' centroid
  rectangle_corners,  // three markers on three corners of a rectangle: the centre is the middle of the diagonal
};

struct MarkerMap {
  std::string take;     // [take] name (default: the TSV file's stem)
  std::string subject;  // [take] subject
  std::size_t max_gap_frames = kDefaultMaxGapFrames;
  std::string shoulder, elbow;              // [arm]
  std::vector<std::string> wrist;           // [arm] wrist: the wrist is these markers' centroid
  std::vector<std::string> back;            // [hand] back: 3 back-of-hand markers, palmar-normal order
  std::vector<std::string> tips, middles;   // [hand] 5 each, thumb → little
  std::optional<SpreadCalibration> spread;  // [hand] flat_spread_m and fist_spread_m, both or neither
  std::string object_name;                  // [object]
  std::vector<std::string> object_markers;
  ObjectLayout layout = ObjectLayout::centroid;
  std::optional<core::Vec3> object_size_m;  // else the markers' extent, each axis at least thickness_m
  double thickness_m = 0.0;
  double margin_m = 0.0;
  SegmentParams segment;  // [segment] rest_speed_m_s, enter_fraction, leave_fraction
};

core::Result<MarkerMap> read_marker_map(const std::string& path);

// Import of a parsed take with a map (the take's markers are checked against the map's names).
core::Result<ImportResult> import_qualisys(MarkerTake take, const MarkerMap& map);
// Reads both files, then the above.
core::Result<ImportResult> import_qualisys_files(const std::string& tsv_path, const std::string& map_path);

// The object's box from its markers' positions in one frame (lab frame, metres).
matcher::ObjectBox object_box_from_markers(const std::vector<core::Vec3>& markers, const MarkerMap& map);

}  // namespace graspd::importers
