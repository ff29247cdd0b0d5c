// What every importer shares once it has per-frame arm, hand and object values: segmentation into reach-to-grasp
// sequences, the convergence factor, the FrameSequences, and the report the CLI prints on stderr.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "core/result.hpp"
#include "importers/gaps.hpp"
#include "importers/segment.hpp"
#include "importers/spread.hpp"
#include "matcher/frames_io.hpp"

namespace graspd::importers {

// One frame of a take before segmentation. `usable` = everything a frame line needs is known.
struct TakeFrame {
  double t_s = 0.0;
  std::optional<core::Vec3> wrist_m;         // for segmentation (also known in frames that are not usable)
  std::optional<matcher::ObjectBox> object;  // the object's box in this frame, when known
  bool usable = false;
  matcher::ArmPositions arm;
  std::vector<double> hand_rad;
  std::optional<std::array<core::Vec3, matcher::kKeypoints>> keypoints_m;
};

struct ImportOptions {
  std::string take;  // sequence ids are <take>-r01, <take>-r02, ...
  std::string subject, object_name;
  double margin_m = 0.0;  // the object's grasp margin
  SegmentParams segment;
  std::optional<SpreadCalibration> spread;  // given by the map; else estimated from the take
  std::vector<std::string> joint_names;
};

struct SequenceSummary {
  std::string id;
  double onset_s = 0.0, grasp_s = 0.0, end_s = 0.0;
  std::size_t frames = 0;   // written
  std::size_t dropped = 0;  // in its time range but not usable
  bool released = true;
  double closest_m = 0.0;  // wrist to object centre at the grasp (smoothed)
};

struct ImportReport {
  std::string source;
  std::size_t frames_in_take = 0, frames_usable = 0;
  GapStats gaps;                       // over every mapped marker (or joint)
  std::vector<std::string> gap_lines;  // per marker with gaps: "thumb_tip: 17 gaps, ..."
  std::vector<SequenceSummary> sequences;
  std::size_t left_out_at_start = 0;
  SpreadCalibration spread;
  std::vector<std::string> notes;  // anything else the operator should read
  std::size_t frames_written() const;
  std::size_t frames_dropped() const;  // unusable frames inside the sequences
};

struct ImportResult {
  std::vector<matcher::FrameSequence> sequences;
  ImportReport report;
};

// Segments `frames` (sampled at frequency_hz), computes cf, and builds the sequences; `report` comes in with the
// importer's own counts. Fails when no usable frame has a hand or no sequence is found.
core::Result<ImportResult> assemble_sequences(const std::vector<TakeFrame>& frames, double frequency_hz,
                                              const ImportOptions& options, ImportReport report);

// A take's default name: its file name without folders and extension ("takes/grasp01.tsv" → "grasp01").
std::string file_stem(const std::string& path);

// The report as lines for stderr: counts, the spread calibration, then one line per sequence.
std::string format_report(const ImportReport& r);

}  // namespace graspd::importers
