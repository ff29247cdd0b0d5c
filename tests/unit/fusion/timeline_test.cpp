// One timeline for captures (host monotonic) and candump logs (wall clock, or monotonic from graspd's emulator).
#include "fusion/timeline.hpp"

#include <gtest/gtest.h>

namespace graspd::fusion {
namespace {

using core::kNsPerSec;
using core::Nanos;

constexpr Nanos kHostStart = 5'000 * kNsPerSec;              // an uptime of 83 minutes
constexpr Nanos kWallStart = 1'765'000'000LL * kNsPerSec;    // December 2025

TEST(CandumpTimeline, WallClockTimesMoveOntoTheCapturesHostClockThroughStartRealtime) {
  const CaptureStart glove{kHostStart, kWallStart};
  // The candump began 0.25 s after the capture; its first frame must land 0.25 s after host_start_ns.
  const CandumpAlignment a = align_candump(glove, kHostStart + 3 * kNsPerSec, kWallStart + kNsPerSec / 4);
  EXPECT_FALSE(a.guessed);
  EXPECT_EQ(kWallStart + kNsPerSec / 4 + a.shift_ns, kHostStart + kNsPerSec / 4);
}

TEST(CandumpTimeline, WithoutStartRealtimeTheFirstRecordsAreAlignedAndSaidSo) {
  const CaptureStart glove{kHostStart, std::nullopt};
  const Nanos first_glove = kHostStart + 3 * kNsPerSec;
  const CandumpAlignment a = align_candump(glove, first_glove, kWallStart + kNsPerSec / 4);
  EXPECT_TRUE(a.guessed);
  EXPECT_EQ(kWallStart + kNsPerSec / 4 + a.shift_ns, first_glove);
  EXPECT_NE(a.how.find("start_realtime_ns"), std::string::npos) << a.how;
}

TEST(CandumpTimeline, MonotonicCandumpTimesAreUsedAsTheyAre) {
  for (const CaptureStart& glove : {CaptureStart{kHostStart, kWallStart}, CaptureStart{kHostStart, std::nullopt}}) {
    const CandumpAlignment a = align_candump(glove, kHostStart, kHostStart + kNsPerSec);
    EXPECT_EQ(a.shift_ns, 0);
    EXPECT_FALSE(a.guessed);
  }
  EXPECT_FALSE(is_wall_clock(40LL * 365 * 86400 * kNsPerSec / 2)) << "20 years of uptime is still monotonic";
  EXPECT_TRUE(is_wall_clock(kWallStart));
}

TEST(StreamRanges, AnExoLogStampedFromZeroDoesNotReachAGloveCaptureOnTheHostClock) {
  const TimeRange glove{kHostStart, kHostStart + 2 * kNsPerSec};
  const TimeRange exo{0, 2 * kNsPerSec};  // `emulate gypsy --candump` alone: stamped from 0 s
  EXPECT_FALSE(reaches(glove, exo, 20 * core::kNsPerMs));
}

TEST(StreamRanges, OverlappingOrAdjoiningWithinTheSlackReaches) {
  const TimeRange glove{kHostStart, kHostStart + 2 * kNsPerSec};
  EXPECT_TRUE(reaches(glove, {kHostStart + kNsPerSec, kHostStart + 5 * kNsPerSec}, 0));
  EXPECT_TRUE(reaches(glove, {kHostStart - 5 * kNsPerSec, kHostStart + 3 * kNsPerSec}, 0)) << "exo spans the glove";
  const Nanos after = kHostStart + 2 * kNsPerSec + 10 * core::kNsPerMs;
  EXPECT_TRUE(reaches(glove, {after, after + kNsPerSec}, 20 * core::kNsPerMs));
  EXPECT_FALSE(reaches(glove, {after, after + kNsPerSec}, 5 * core::kNsPerMs));
  const Nanos before = kHostStart - 10 * core::kNsPerMs;
  EXPECT_TRUE(reaches(glove, {before - kNsPerSec, before}, 20 * core::kNsPerMs));
  EXPECT_FALSE(reaches(glove, {before - kNsPerSec, before}, 5 * core::kNsPerMs));
}

TEST(StreamRanges, RangeTextGivesSecondsOnTheHostClock) {
  EXPECT_EQ(range_text({kHostStart, kHostStart + 2'500 * core::kNsPerMs}), "5000.000..5002.500 s");
}

}  // namespace
}  // namespace graspd::fusion
