// Frames interchange (docs/frames-interchange.md): JSON lines, one arm-and-hand frame a line, grouped into
// sequences (one reach-to-grasp each). Importers write it; `tree build` and `eval` read it. Parse errors name the
// source, the line and the field, e.g. `frames.jsonl line 3: field "wrist[1]": expected a number`.
#pragma once

#include <array>
#include <istream>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry.hpp"
#include "core/result.hpp"
#include "core/time.hpp"
#include "matcher/tag.hpp"
#include "matcher/zones.hpp"

namespace graspd::matcher {

struct FrameRecord {
  std::string sequence, subject, object_name;
  ObjectBox object;                         // lab frame, metres
  core::Nanos t_ns = 0;                     // from the sequence's source clock ("t", seconds, in the file)
  std::optional<ArmPositions> positions;    // shoulder, elbow, wrist when known
  std::optional<ArmComponents> components;  // given directly when positions are not
  core::Vec3 effector_m;                    // the wrist unless given
  std::vector<double> hand_rad;             // the same count on every line of a file
  std::optional<std::array<core::Vec3, kKeypoints>> keypoints_m;  // 5 fingertips thumb → little, 3 palm points
  double cf = 0.0;                                                // convergence factor: 0 = fist, 1 = flat hand
};

// Consecutive lines of one sequence id, in time order. Its subject, object name and object are its first line's.
struct FrameSequence {
  std::string id, subject, object_name;
  ObjectBox object;
  std::vector<std::string> joint_names;  // the file's "joints" (may be empty)
  std::vector<FrameRecord> frames;
};

// One line. A line's "joints" (when present) goes to *joints_out.
core::Result<FrameRecord> parse_frame_line(std::string_view line, std::vector<std::string>* joints_out = nullptr);
// Non-empty `joints` adds "joints" (written on the first line of each sequence).
std::string format_frame_line(const FrameRecord& f, std::span<const std::string> joints = {});

// Reads every non-blank line; `source` names the input in errors. Fails when a sequence's lines are not
// consecutive, its times do not increase, its subject or object name changes, or the hand angle count or the
// joint names differ between lines.
core::Result<std::vector<FrameSequence>> read_frames(std::istream& in, const std::string& source);
core::Result<std::vector<FrameSequence>> read_frames(const std::string& path);

// The whole file at once, atomically: <path>.tmp, fsync, rename over <path>, fsync of the directory.
core::Status write_frames(const std::string& path, std::span<const FrameSequence> seqs);
std::string format_frames(std::span<const FrameSequence> seqs);

}  // namespace graspd::matcher
