// The automatic trial trigger: wrist speed from fused frames, motion onset and offset with hold times, and the
// pre-roll ring of recent frames and raw chunks so an automatic clip starts before the motion does. Pure: every
// time is an argument (host ns).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <variant>
#include <vector>

#include "core/geometry.hpp"
#include "core/time.hpp"
#include "graspd/v1/clip.pb.h"

namespace graspd::recorder {

struct MotionTriggerOptions {
  double onset_speed_mps = 0.15;                    // onset: wrist speed above this ...
  core::Nanos onset_hold_ns = 50 * core::kNsPerMs;  // ... for at least this long
  double offset_speed_mps = 0.05;                   // offset: wrist speed below this ...
  core::Nanos offset_hold_ns = 300 * core::kNsPerMs;  // ... for at least this long
  // Speed is |wrist(t) - wrist(t0)| / (t - t0) with t0 the newest earlier frame at least this much older, so
  // one frame's jitter does not make a speed spike. 0 = consecutive frames.
  core::Nanos speed_window_ns = 20 * core::kNsPerMs;
  core::Nanos max_frame_gap_ns = 200 * core::kNsPerMs;  // no speed across a longer gap (history restarts)
  core::Nanos pre_roll_ns = 500 * core::kNsPerMs;       // kept before an automatic trial's onset
};

enum class MotionEdge { none, onset, offset };

// Onset / offset detection on one wrist track. Stale frames (no arm state) are ignored. The trigger arms once
// the wrist has been still (below the offset speed for the offset hold): no onset before that, so a track that
// begins mid-motion does not start a trial half way through a reach.
class MotionTrigger {
 public:
  explicit MotionTrigger(MotionTriggerOptions options = {});

  // Feeds one frame; returns the edge this frame completes, if any. Edge times: edge_ns().
  MotionEdge update(core::Nanos t_ns, const core::Vec3& wrist_m);
  void reset();  // forget the track and the state (not moving)

  bool moving() const { return moving_; }
  bool armed() const { return armed_; }
  std::optional<double> speed_mps() const { return speed_; }  // last computed speed
  // When the run that made the last edge began: the first frame above the onset speed (onset) or below the
  // offset speed (offset).
  core::Nanos edge_ns() const { return edge_ns_; }
  const MotionTriggerOptions& options() const { return options_; }

 private:
  struct Point {
    core::Nanos t_ns;
    core::Vec3 wrist_m;
  };
  MotionEdge arm(core::Nanos t_ns, double speed_mps);

  MotionTriggerOptions options_;
  bool armed_ = false;
  std::deque<Point> track_;
  std::optional<double> speed_;
  bool moving_ = false;
  std::optional<core::Nanos> run_start_ns_;  // start of the current run towards the other state
  core::Nanos edge_ns_ = 0;
};

// The last pre_roll_ns of raw chunks and frames, in arrival order, so a clip can begin before its trigger.
class PreRollBuffer {
 public:
  using Item = std::variant<v1::RawChunk, v1::ClipFrame>;
  struct Entry {
    core::Nanos t_ns;  // raw: host_ns; frame: t_ns
    Item item;
  };

  explicit PreRollBuffer(core::Nanos span_ns = 500 * core::kNsPerMs) : span_ns_(span_ns) {}
  void push_raw(const v1::RawChunk& raw, core::Nanos now_ns);
  void push_frame(const v1::ClipFrame& frame, core::Nanos now_ns);
  // Entries whose time is at or after since_ns, oldest first; the buffer is emptied.
  std::vector<Entry> take(core::Nanos since_ns);
  void clear() { entries_.clear(); }
  std::size_t size() const { return entries_.size(); }
  core::Nanos span_ns() const { return span_ns_; }

 private:
  void prune(core::Nanos now_ns);
  core::Nanos span_ns_;
  std::deque<Entry> entries_;
};

}  // namespace graspd::recorder
