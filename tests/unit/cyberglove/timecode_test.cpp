// The CyberGlove III hi-res time code "HH:MM:SS:FF:n" as device time: parsing, sub-frames of the multiplier,
// malformed codes, and the unwrap across midnight.
#include "drivers/cyberglove/timecode.hpp"

#include <gtest/gtest.h>

#include <string>

namespace graspd::drivers::cyberglove {
namespace {

std::array<char, kHiresTimeChars> code(const std::string& s) {
  std::array<char, kHiresTimeChars> a{};
  for (std::size_t i = 0; i < a.size() && i < s.size(); ++i) a[i] = s[i];
  return a;
}

TEST(HiresTimecode, CountsHoursMinutesSecondsFramesAndSubFrames) {
  const auto tc = parse_timecode(code("01:02:03:15:2"), 3);
  ASSERT_TRUE(tc);
  EXPECT_EQ(timecode_ns(*tc, 3), 3723 * core::kNsPerSec + (15 * 3 + 2) * core::kNsPerSec / 90);
  // With multiplier 1 (30 Hz) a frame is 1/30 s and the sub-frame is always 0.
  EXPECT_EQ(timecode_ns(*parse_timecode(code("00:00:01:29:0"), 1), 1), core::kNsPerSec + 29 * core::kNsPerSec / 30);
}

TEST(HiresTimecode, MalformedCodesHaveNoTime) {
  for (const char* bad : {"01-02:03:15:2", "24:00:00:00:0", "00:60:00:00:0", "00:00:00:30:0", "00:00:00:00:3",
                          "0a:00:00:00:0", "00:00:00:00:x"}) {
    EXPECT_FALSE(parse_timecode(code(bad), 3)) << bad;
  }
  TimecodeClock clock(3);
  EXPECT_FALSE(clock.to_ns(code("xx:00:00:00:0")));
}

TEST(HiresTimecode, ClockKeepsIncreasingAcrossMidnight) {
  TimecodeClock clock(3);
  const auto before = clock.to_ns(code("23:59:59:29:2"));
  const auto after = clock.to_ns(code("00:00:00:00:0"));
  ASSERT_TRUE(before && after);
  EXPECT_EQ(*after - *before, core::kNsPerSec / 90 + 1) << "one sub-frame (integer ns of the day's grid)";
  EXPECT_EQ(*clock.to_ns(code("00:00:01:00:0")), 24 * 3600 * core::kNsPerSec + core::kNsPerSec);
  // A small step back (a late or repeated record) is not a new day.
  EXPECT_LT(*clock.to_ns(code("00:00:00:29:0")), *after + core::kNsPerSec);
}

}  // namespace
}  // namespace graspd::drivers::cyberglove
