// A clip (or a session's clips) as XDF streams (docs/xdf-export.md): the fused frames, the glove's joint angles and
// raw values, the exoskeleton's joint angles and raw counts, and the trial's events as a marker stream. Pure:
// clip bytes in, xdf::File out; xdf::write_file writes it.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "recorder/xdf_writer.hpp"

namespace graspd::recorder {

// Stream ids, in file order.
enum XdfStreamId : std::uint32_t {
  kXdfFused = 1,       // "graspd fused frames": 33 keypoint coordinates (m), cf, stale; at the frames' t_ns
  kXdfGloveAngles = 2,  // "graspd glove angles": the frames' joint angles (rad), at the frames' t_ns
  kXdfGloveRaw = 3,    // "graspd glove raw": the decoded records' sensor values, at their host arrival
  kXdfExoAngles = 4,   // "graspd exoskeleton angles": the 7 arm axes (rad) from the header's calibration
  kXdfExoRaw = 5,      // "graspd exoskeleton raw": the decoded frames' 12-bit counts, at their host arrival
  kXdfMarkers = 6,     // "graspd markers": one string a trial event, "<kind> <trial_id>[: <text>]"
  // With a move tree (graspctl ... --xdf --tree, which runs the matcher): the predictions at the frames' t_ns.
  kXdfPredictions = 7,   // "graspd predictions": zone (0 far, 1 near, 2 inside), cf, distance, fallback
  kXdfPredictedTags = 8,  // "graspd predicted tags": the chosen "<clip> <frame>"
};

struct ClipXdf {
  xdf::File file;
  // What was left out, one line each, naming the clip: a skipped (damaged) range ("<clip>: offset N: reason (B
  // bytes skipped)"), or exoskeleton angles the header's calibration cannot give. Empty: nothing.
  std::vector<std::string> warnings;
  bool damaged = false;  // a clip had a skipped range (its frames and bytes there are not in the file)
};

struct NamedClip {
  std::string name;                  // for messages (the file's path)
  std::span<const std::uint8_t> bytes;
};

// One XDF file from the clips, in the given order (a session: its clips by time). Every clip's samples go into the
// same six streams; a session's clips must agree on the glove's sensor count and the exoskeleton's channel count
// (the error names the clip and the field). Fails on a clip with no readable header, naming it and the offset.
core::Result<ClipXdf> clips_to_xdf(const std::vector<NamedClip>& clips);

// The marker text of an event: "<kind> <trial_id>", then ": <text>" when the event has text.
std::string xdf_marker_text(const std::string& trial_id, int kind, const std::string& text);

}  // namespace graspd::recorder
