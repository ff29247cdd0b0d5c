// Linear interpolation across short marker gaps.
#include "importers/gaps.hpp"

namespace graspd::importers {

GapStats fill_short_gaps(MarkerTrack& track, std::size_t max_gap_frames) {
  GapStats st;
  std::size_t i = 0;
  while (i < track.size()) {
    if (track[i]) {
      ++i;
      continue;
    }
    const std::size_t start = i;
    while (i < track.size() && !track[i]) ++i;
    const std::size_t len = i - start;
    const bool closed = start > 0 && i < track.size();
    if (closed && len <= max_gap_frames) {
      const core::Vec3 a = *track[start - 1];
      const core::Vec3 b = *track[i];
      for (std::size_t k = 0; k < len; ++k) {
        track[start + k] = core::lerp(a, b, static_cast<double>(k + 1) / static_cast<double>(len + 1));
      }
      ++st.gaps_filled;
      st.frames_filled += len;
    } else {
      ++st.gaps_left;
      st.frames_left += len;
    }
  }
  return st;
}

}  // namespace graspd::importers
