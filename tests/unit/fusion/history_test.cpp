// Stream history: interpolation, bounded and flagged extrapolation, gaps and silence give stale, ring overflow.
#include "fusion/history.hpp"

#include <gtest/gtest.h>

namespace graspd::fusion {
namespace {

using core::kNsPerMs;

struct Level {
  double v = 0.0;
};
Level lerp_state(const Level& a, const Level& b, double f) { return {a.v + (b.v - a.v) * f}; }

History<Level> ramp(HistoryOptions o = {}) {
  History<Level> h(o);
  // 1 unit per ms, a sample every 10 ms from t = 1000 ms to 1100 ms.
  for (int i = 0; i <= 10; ++i) EXPECT_TRUE(h.push((1000 + 10 * i) * kNsPerMs, {1000.0 + 10 * i}));
  return h;
}

TEST(History, AnEmptyHistoryIsStale) {
  History<Level> h;
  const auto s = h.at(0);
  EXPECT_EQ(s.reach, Reach::stale);
  EXPECT_FALSE(s.value.has_value());
}

TEST(History, InterpolatesBetweenTheSamplesAroundT) {
  const History<Level> h = ramp();
  for (core::Nanos t : {1000 * kNsPerMs, 1003 * kNsPerMs + 250'000, 1055 * kNsPerMs, 1099 * kNsPerMs}) {
    const auto s = h.at(t);
    ASSERT_EQ(s.reach, Reach::interpolated) << t;
    EXPECT_NEAR(s.value->v, static_cast<double>(t) / kNsPerMs, 1e-9) << t;
  }
  EXPECT_EQ(h.at(1100 * kNsPerMs).reach, Reach::interpolated);  // exactly on the newest sample
}

TEST(History, ExtrapolatesUpToTheBoundAndFlagsItThenGoesStale) {
  const History<Level> h = ramp();
  const auto ahead = h.at(1115 * kNsPerMs);
  ASSERT_EQ(ahead.reach, Reach::extrapolated);
  EXPECT_NEAR(ahead.value->v, 1115.0, 1e-9);  // linear through the last two samples
  EXPECT_EQ(h.at(1120 * kNsPerMs).reach, Reach::extrapolated);
  const auto past = h.at(1120 * kNsPerMs + 1);
  EXPECT_EQ(past.reach, Reach::stale);
  EXPECT_FALSE(past.value.has_value());
  const auto before = h.at(990 * kNsPerMs);
  ASSERT_EQ(before.reach, Reach::extrapolated);
  EXPECT_NEAR(before.value->v, 990.0, 1e-9);
  EXPECT_EQ(h.at(979 * kNsPerMs).reach, Reach::stale);
}

TEST(History, TheBoundIsConfigurable) {
  HistoryOptions o;
  o.max_extrapolation_ns = 5 * kNsPerMs;
  const History<Level> h = ramp(o);
  EXPECT_EQ(h.at(1105 * kNsPerMs).reach, Reach::extrapolated);
  EXPECT_EQ(h.at(1106 * kNsPerMs).reach, Reach::stale);
}

TEST(History, ASilentStretchIsNotInterpolatedAcross) {
  History<Level> h;
  h.push(0, {0.0});
  h.push(10 * kNsPerMs, {10.0});
  h.push(510 * kNsPerMs, {510.0});  // half a second of silence before this sample
  const auto near_start = h.at(25 * kNsPerMs);
  ASSERT_EQ(near_start.reach, Reach::extrapolated);
  EXPECT_DOUBLE_EQ(near_start.value->v, 10.0);  // held at the gap's edge, not drawn toward 510
  EXPECT_EQ(h.at(250 * kNsPerMs).reach, Reach::stale);
  const auto near_end = h.at(495 * kNsPerMs);
  ASSERT_EQ(near_end.reach, Reach::extrapolated);
  EXPECT_DOUBLE_EQ(near_end.value->v, 510.0);
  // Past the newest sample, a neighbour beyond the gap is not used for a slope: the value is held.
  const auto ahead = h.at(520 * kNsPerMs);
  ASSERT_EQ(ahead.reach, Reach::extrapolated);
  EXPECT_DOUBLE_EQ(ahead.value->v, 510.0);
}

TEST(History, ASingleSampleIsHeldWithinTheBound) {
  History<Level> h;
  h.push(100, {7.0});
  EXPECT_EQ(h.at(100).reach, Reach::interpolated);
  const auto s = h.at(100 + 10 * kNsPerMs);
  ASSERT_EQ(s.reach, Reach::extrapolated);
  EXPECT_DOUBLE_EQ(s.value->v, 7.0);
}

TEST(History, TheRingKeepsTheNewestSamplesAndForgetsTheOldest) {
  HistoryOptions o;
  o.capacity = 4;
  History<Level> h(o);
  for (int i = 0; i < 10; ++i) h.push(i * kNsPerMs, {static_cast<double>(i)});
  EXPECT_EQ(h.size(), 4u);
  EXPECT_EQ(*h.oldest_ns(), 6 * kNsPerMs);
  EXPECT_EQ(*h.newest_ns(), 9 * kNsPerMs);
  EXPECT_NEAR(h.at(7 * kNsPerMs + 500'000).value->v, 7.5, 1e-9);
  EXPECT_EQ(h.at(6 * kNsPerMs - 21 * kNsPerMs).reach, Reach::stale);
}

TEST(History, RefusesSamplesOlderThanTheNewestAndReplacesAnEqualTime) {
  History<Level> h;
  EXPECT_TRUE(h.push(100, {1.0}));
  EXPECT_FALSE(h.push(99, {2.0}));
  EXPECT_TRUE(h.push(100, {3.0}));
  EXPECT_EQ(h.size(), 1u);
  EXPECT_DOUBLE_EQ(h.at(100).value->v, 3.0);
}

}  // namespace
}  // namespace graspd::fusion
