// Offline clip replay (issue 4): a clip's raw device bytes back through the real codecs into samples with their
// recorded host times, then through a fusion::Fuser built from the clip header's calibration, and the re-fused
// frames compared with the frames the clip stores. Pure: bytes in, a report out. `graspctl clip replay` prints
// it; tests use it as a fixture check ("every recorded session is a replay fixture").
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/subject.hpp"
#include "fusion/fuser.hpp"
#include "recorder/clip_replay_clock.hpp"
#include "recorder/clip_replay_devices.hpp"
#include "recorder/clip_replay_walk.hpp"

namespace graspd::recorder {

// How far a re-fused frame may be from the stored one and still match (why these values: clip_replay.cpp).
struct ReplayTolerance {
  core::Nanos t_ns = 4 * core::kNsPerMs;  // frame time (the replay's clock fit is warmed from the clip's arrivals)
  double position_m = 0.005;               // shoulder, elbow, wrist, fingertips, palm
  double hand_rad = 1e-9;                  // the glove's joint angles: a pure function of the raw bytes
  double cf = 1e-9;                        // convergence factor: likewise
  // Stored frames with no re-fused frame (and the reverse) allowed at each end of the clip: records sampled
  // before the clip's first chunk that arrived after it, or sampled before its end and arriving after it.
  std::size_t edge_frames = 3;
};

// Recorded frames' wait for the arm, in every front end (capture/fusion_policy.hpp): more than one 120 Hz
// exoskeleton period plus a USB-serial adapter's 16 ms batching, so the arm is interpolated.
inline constexpr core::Nanos kRecordedFuseDelayNs = 40 * core::kNsPerMs;

// The wait the header's frames were fused with: ClipHeader.fuse_delay_ns when set; without it, 0 for a clip graspd
// recorded (its devices carry the config_name option: it fused recorded frames at once) and kRecordedFuseDelayNs
// for graspctl's sessions and `graspctl sim dataset`.
core::Nanos recorded_fuse_delay_ns(const v1::ClipHeader& header);

struct ReplayOptions {
  // The Fuser's wait for the arm; none: the clip's own (recorded_fuse_delay_ns).
  std::optional<core::Nanos> max_delay_ns;
  core::Nanos max_extrapolation_ns = 20 * core::kNsPerMs;  // the Fuser's default
  ReplayTolerance tolerance;
  // Start each device's clock fit as warm as the recorder's was, from the take's own arrivals
  // (clip_replay_clock.hpp); false: cold at the take's first samples, as replays did before.
  bool warm_clocks = true;
};

struct FieldDelta {
  std::string field;          // t_ns, shoulder, elbow, wrist, fingertips, palm, hand_rad, cf
  double max_abs = 0.0;       // ns for t_ns, metres, radians, cf units
  std::size_t at_frame = 0;   // stored frame index where the maximum is
};

struct FrameMismatch {
  std::size_t frame = 0;      // stored frame index
  std::int64_t t_ns = 0;      // the stored frame's time
  std::string field;          // what is out of tolerance (or "unpaired", "stale")
  double delta = 0.0;
};

struct FrameComparison {
  std::size_t stored = 0, replayed = 0, paired = 0;
  std::size_t stored_only = 0, replayed_only = 0;    // frames without a partner (anywhere)
  std::size_t unpaired_inside = 0;                   // ... of those, away from the clip's ends (a real loss)
  std::size_t stale_mismatches = 0;                  // paired frames whose stale flags differ
  std::vector<FieldDelta> fields;                    // max |Δ| per field over paired frames
  // Paired frames out of tolerance in t_ns alone (stale flag, positions, hand_rad and cf all within it): their time
  // is the recorder's device-clock fit at that sample, whose state the clip does not store (clip_replay_clock.hpp).
  std::size_t t_ns_only = 0;
  std::size_t t_ns_only_first = 0, t_ns_only_last = 0;  // stored frame indices of the first and the last of them
  double t_ns_only_max = 0.0;                           // their largest |Δt|, ns
  bool only_t_ns = false;                               // a mismatch, and every out-of-tolerance frame is t_ns only
  std::optional<FrameMismatch> first_mismatch;
  bool match = false;                                // everything within the tolerance
};

struct ClipReplay {
  ClipContents contents;                  // what the walk read (header, raw chunks, stored frames, bad stretches)
  DeviceReplay glove, exo;
  std::vector<fusion::FusedFrame> frames;  // re-fused
  fusion::FuserStats fuser_stats;          // the take's samples and frames (the clocks' prior observations not counted)
  ReplayClocks clocks;
  core::Nanos max_delay_ns = 0;           // the wait the replay fused with, and where it is from: "clip header",
  std::string max_delay_from;             // "graspd's clips without it", "graspctl's clips without it" or "asked"

  FrameComparison comparison;
  std::vector<std::string> notes;         // e.g. "no raw chunks for gypsy: nothing to re-fuse"
  bool re_fused = false;                   // both devices had samples and fusion ran
};

// The subject (calibration, segment lengths, channel map) the clip header carries. Errors name the header field.
core::Result<core::Subject> subject_from_header(const v1::ClipHeader& header);

// Never fails on damaged data (bad chunks are skipped and reported); fails only when there is no header or the
// header's calibration is not a usable subject.
core::Result<ClipReplay> replay_clip(std::span<const std::uint8_t> file, const ReplayOptions& options = {});

// Pairs frames in order, the k-th stored with the k-th re-fused frame, leaving frames unpaired only where the
// frame times say one is missing (clip_replay_align.hpp); then measures every field of every pair.
FrameComparison compare_frames(const std::vector<v1::ClipFrame>& stored, const std::vector<fusion::FusedFrame>& replayed,
                               const ReplayTolerance& tolerance);

}  // namespace graspd::recorder
