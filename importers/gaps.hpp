// Marker dropouts: short gaps are filled by linear interpolation between the samples on both sides; longer gaps,
// and gaps at the start or end of a take (one side unknown), stay empty, so the frames they cover are dropped
// rather than given an invented hand.
#pragma once

#include <cstddef>

#include "importers/qualisys_tsv.hpp"

namespace graspd::importers {

inline constexpr std::size_t kDefaultMaxGapFrames = 10;  // 0.1 s at 100 Hz

struct GapStats {
  std::size_t gaps_filled = 0;  // runs of missing frames that were interpolated
  std::size_t frames_filled = 0;
  std::size_t gaps_left = 0;  // runs left missing (longer than the limit, or open at an end)
  std::size_t frames_left = 0;
  GapStats& operator+=(const GapStats& o) {
    gaps_filled += o.gaps_filled, frames_filled += o.frames_filled, gaps_left += o.gaps_left,
        frames_left += o.frames_left;
    return *this;
  }
};

// Fills every gap of at most max_gap_frames missing frames that has a sample on both sides.
GapStats fill_short_gaps(MarkerTrack& track, std::size_t max_gap_frames);

}  // namespace graspd::importers
