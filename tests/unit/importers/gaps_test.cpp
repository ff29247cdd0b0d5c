// Gap filling: short closed gaps are interpolated linearly; long gaps and gaps at an end stay missing, counted.
#include <gtest/gtest.h>

#include "importers/gaps.hpp"

namespace graspd::importers {
namespace {

MarkerTrack track(const std::string& pattern) {  // 'x' = seen at (i, 2i, 0), '.' = missing
  MarkerTrack t;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    const auto x = static_cast<double>(i);
    t.push_back(pattern[i] == 'x' ? std::optional(core::Vec3{x, 2.0 * x, 0.0}) : std::nullopt);
  }
  return t;
}

TEST(Gaps, AShortGapIsInterpolatedOnTheLineBetweenItsEnds) {
  MarkerTrack t = track("xx...xx");
  const GapStats st = fill_short_gaps(t, 3);
  EXPECT_EQ(st.gaps_filled, 1u);
  EXPECT_EQ(st.frames_filled, 3u);
  EXPECT_EQ(st.gaps_left, 0u);
  for (std::size_t i = 0; i < t.size(); ++i) {
    ASSERT_TRUE(t[i]) << i;
    EXPECT_NEAR(t[i]->x, static_cast<double>(i), 1e-12) << i;
    EXPECT_NEAR(t[i]->y, 2.0 * static_cast<double>(i), 1e-12) << i;
  }
}

TEST(Gaps, LongGapsAndGapsAtAnEndStayMissingAndAreCounted) {
  MarkerTrack t = track("..xx....x.xx.");
  const GapStats st = fill_short_gaps(t, 3);
  EXPECT_EQ(st.gaps_filled, 1u);  // the single frame at 9
  EXPECT_EQ(st.frames_filled, 1u);
  EXPECT_EQ(st.gaps_left, 3u);  // the start (2), the 4-frame gap, the end (1)
  EXPECT_EQ(st.frames_left, 7u);
  EXPECT_FALSE(t[0]);
  EXPECT_FALSE(t[5]);
  EXPECT_TRUE(t[9]);
  EXPECT_FALSE(t[12]);
  MarkerTrack none = track("xxx");
  EXPECT_EQ(fill_short_gaps(none, 3).gaps_filled + fill_short_gaps(none, 3).gaps_left, 0u);
  MarkerTrack zero = track("x.x");
  EXPECT_EQ(fill_short_gaps(zero, 0).gaps_left, 1u) << "a limit of 0 fills nothing";
}

}  // namespace
}  // namespace graspd::importers
