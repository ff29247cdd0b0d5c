// Splits a take into its reach-to-grasp sequences from the wrist's distance to the object and its speed alone
// (importers/README.md "Segmentation"):
//  1. d(i) = |wrist − object centre|, smoothed by a centred moving average of smooth_frames; frames where either is
//     unknown are skipped.
//  2. near = 5th percentile of d, rest = 95th; an approach starts where d falls below near + enter_fraction ×
//     (rest − near) and ends where it rises above near + leave_fraction × (rest − near) (hysteresis).
//  3. grasp = the frame of the approach's smallest d (the closest approach).
//  4. onset = the last frame before the approach whose wrist speed is below rest_speed_m_s (the hand at rest),
//     after the previous sequence's end; release back to rest = the first such frame after the approach, before
//     the next one. Where the hand never comes to rest between two approaches, both are the frame of largest d
//     between them (the turn back toward the object).
// An approach under way when the take starts has no onset and is left out; one still under way when it ends is
// kept, marked released = false.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "core/geometry.hpp"

namespace graspd::importers {

struct SegmentParams {
  double rest_speed_m_s = 0.05;
  double enter_fraction = 0.35;
  double leave_fraction = 0.65;
  std::size_t smooth_frames = 9;
  double min_range_m = 0.05;  // rest − near below this: the hand never approaches, no sequences
};

struct Segment {
  std::size_t onset = 0, grasp = 0, end = 0;  // frame indices, onset ≤ grasp ≤ end
  bool released = true;                       // false: the take ends before the hand leaves the object
  double closest_m = 0.0;                     // smoothed d at the grasp
};

struct Segmentation {
  std::vector<Segment> segments;
  std::size_t left_out_at_start = 0;  // approaches already under way at the first frame
  double near_m = 0.0, rest_m = 0.0;  // the two percentiles of d
};

// wrist and object centre per frame (nullopt: unknown), sampled at frequency_hz.
Segmentation segment_reaches(std::span<const std::optional<core::Vec3>> wrist,
                             std::span<const std::optional<core::Vec3>> object_center, double frequency_hz,
                             const SegmentParams& params = {});

}  // namespace graspd::importers
