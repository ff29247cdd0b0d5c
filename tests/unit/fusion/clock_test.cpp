// Device clocks: ±200 ppm drift and ±2 ms arrival jitter removed to within 1 ms, monotonic, resets survived.
#include "fusion/clock.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "core/samples.hpp"

namespace graspd::fusion {
namespace {

using core::Nanos;
using core::kNsPerMs;
using core::kNsPerSec;

// A simulated device: samples taken every `period_ns` of host time (the truth), stamped with the device's own
// clock running at (1 + drift), arriving with uniform ±jitter.
struct SimStream {
  Nanos host_start_ns = 5'000 * kNsPerSec;  // an uptime of well over an hour: large absolute values
  Nanos period_ns = 10 * kNsPerMs;
  double drift = 0.0;
  Nanos jitter_ns = 2 * kNsPerMs;
  std::mt19937_64 rng{42};

  Nanos truth(std::int64_t k) const { return host_start_ns + k * period_ns; }
  Nanos arrival(std::int64_t k) {
    std::uniform_int_distribution<Nanos> j(-jitter_ns, jitter_ns);
    return truth(k) + j(rng);
  }
};

// Glove: the device clock is a 32-bit 115200 Hz tick counter that starts near its wrap.
struct GloveTicks {
  explicit GloveTicks(double d, std::uint32_t start = 0xFFFF'0000u) : drift(d), start_ticks(start) {}
  double drift;
  std::uint32_t start_ticks;
  core::CounterUnwrapper<32> unwrap;
  Nanos device_ns(Nanos since_start_ns) {
    const double ticks = static_cast<double>(since_start_ns) * (1.0 + drift) * core::kGloveTickHz / 1e9;
    const auto raw = static_cast<std::uint32_t>(start_ticks + static_cast<std::uint64_t>(std::floor(ticks)));
    return core::glove_ticks_to_ns(unwrap.unwrap(raw));
  }
};

struct Errors {
  double max_abs_ns = 0.0;
  double mean_abs_ns = 0.0;
  bool monotonic = true;
};

// Runs n samples through a clock; errors are measured from sample `from` on.
Errors run(DeviceClock& clock, SimStream& sim, std::int64_t n, std::int64_t from,
           const std::function<Nanos(std::int64_t)>& device_ns) {
  Errors e;
  Nanos last = INT64_MIN;
  double sum = 0.0;
  for (std::int64_t k = 0; k < n; ++k) {
    const Nanos mapped = clock.update(device_ns(k), sim.arrival(k));
    e.monotonic = e.monotonic && mapped >= last;
    last = mapped;
    if (k < from) continue;
    const double err = std::abs(static_cast<double>(mapped - sim.truth(k)));
    e.max_abs_ns = std::max(e.max_abs_ns, err);
    sum += err;
  }
  e.mean_abs_ns = sum / static_cast<double>(n - from);
  return e;
}

TEST(DeviceClock, GloveTicksWithDriftAndJitterMapWithinOneMillisecondAfterWarmUp) {
  for (double ppm : {-200.0, 0.0, 200.0}) {
    SimStream sim;
    sim.drift = ppm * 1e-6;
    GloveTicks glove{sim.drift};
    DeviceClock clock;
    const Errors e = run(clock, sim, 6000, 200, [&](std::int64_t k) { return glove.device_ns(k * sim.period_ns); });
    EXPECT_LT(e.max_abs_ns, 1.0 * kNsPerMs) << ppm << " ppm";
    EXPECT_LT(e.mean_abs_ns, 0.25 * kNsPerMs) << ppm << " ppm";
    EXPECT_TRUE(e.monotonic);
    EXPECT_NEAR(clock.slope(), 1.0 / (1.0 + sim.drift), 20e-6) << ppm << " ppm";
    EXPECT_EQ(clock.stats().resets, 0u);
  }
}

TEST(DeviceClock, ExoCounterTimesNominalPeriodMapsWithinOneMillisecond) {
  for (double ppm : {-200.0, 200.0}) {
    SimStream sim;
    sim.drift = ppm * 1e-6;
    sim.period_ns = static_cast<Nanos>(std::llround(1e9 / 120.0 / (1.0 + sim.drift)));  // 120 Hz of device time
    core::CounterUnwrapper<16> unwrap;
    DeviceClock clock;
    const Nanos nominal_ns = kNsPerSec / 120;
    const Errors e = run(clock, sim, 7200, 240, [&](std::int64_t k) {
      const auto counter = static_cast<std::uint16_t>(65'000 + k);  // wraps after 536 frames
      return unwrap.unwrap(counter) * nominal_ns;
    });
    EXPECT_LT(e.max_abs_ns, 1.0 * kNsPerMs) << ppm << " ppm";
    EXPECT_TRUE(e.monotonic);
  }
}

TEST(DeviceClock, FollowsAChangeOfDrift) {
  SimStream sim;
  DeviceClock clock;
  // Device time: +200 ppm for the first 30 s, then −200 ppm (continuous).
  const std::int64_t knee = 3000;
  auto device = [&](std::int64_t k) {
    const double t = static_cast<double>(k * sim.period_ns);
    const double knee_t = static_cast<double>(knee * sim.period_ns);
    const double d = k < knee ? t * (1 + 200e-6) : knee_t * (1 + 200e-6) + (t - knee_t) * (1 - 200e-6);
    return static_cast<Nanos>(d) + 777 * kNsPerSec;
  };
  run(clock, sim, knee + 2000, knee + 2000, device);  // through the knee and 20 s of settling
  Errors settled;
  double max_err = 0.0;
  for (std::int64_t k = knee + 2000; k < knee + 6000; ++k) {
    const Nanos mapped = clock.update(device(k), sim.arrival(k));
    max_err = std::max(max_err, std::abs(static_cast<double>(mapped - sim.truth(k))));
  }
  EXPECT_LT(max_err, 1.0 * kNsPerMs);
  EXPECT_NEAR(clock.slope(), 1.0 / (1 - 200e-6), 40e-6);
}

TEST(DeviceClock, ADeviceResetRestartsTheFitAndTimeKeepsGoingForward) {
  SimStream sim;
  GloveTicks glove{150e-6};
  DeviceClock clock;
  run(clock, sim, 1000, 1000, [&](std::int64_t k) { return glove.device_ns(k * sim.period_ns); });
  // The glove is power-cycled: its counter restarts from 0 (a step back of hours of ticks).
  GloveTicks restarted{150e-6, 0};
  Nanos last = INT64_MIN;
  double max_err = 0.0;
  for (std::int64_t k = 1000; k < 3000; ++k) {
    const Nanos mapped = clock.update(restarted.device_ns((k - 1000) * sim.period_ns), sim.arrival(k));
    EXPECT_GE(mapped, last) << k;
    last = mapped;
    if (k >= 1200) max_err = std::max(max_err, std::abs(static_cast<double>(mapped - sim.truth(k))));
  }
  EXPECT_EQ(clock.stats().resets, 1u);
  EXPECT_LT(max_err, 1.0 * kNsPerMs);
}

TEST(DeviceClock, ADeviceClockJumpingAheadIsFollowedWithoutFreezingTheOutput) {
  SimStream sim;
  DeviceClock clock;
  auto device = [&](std::int64_t k) { return k * sim.period_ns + (k >= 1000 ? 30 * kNsPerSec : 0); };
  Nanos last = INT64_MIN;
  double max_err = 0.0;
  for (std::int64_t k = 0; k < 3000; ++k) {
    const Nanos mapped = clock.update(device(k), sim.arrival(k));
    EXPECT_GE(mapped, last);
    last = mapped;
    // Around the jump each sample is placed no later than its arrival (never 30 s in the future).
    if (k >= 200) max_err = std::max(max_err, std::abs(static_cast<double>(mapped - sim.truth(k))));
    if (k >= 1000 && k < 1010) {
      EXPECT_LE(mapped, sim.truth(k) + 2 * kNsPerMs) << k;
    }
  }
  EXPECT_EQ(clock.stats().resets, 1u);
  EXPECT_LT(max_err, 6.0 * kNsPerMs);  // only the few samples of the jump are off by their jitter
  EXPECT_LT(std::abs(static_cast<double>(last - sim.truth(2999))), 1.0 * kNsPerMs);
}

TEST(DeviceClock, ABurstOfLateArrivalsIsNotMistakenForAReset) {
  SimStream sim;
  DeviceClock clock;
  double max_err = 0.0;
  for (std::int64_t k = 0; k < 3000; ++k) {
    Nanos arrival = sim.arrival(k);
    // The host stalls for 250 ms: samples 1500..1524 queue up and arrive together when it wakes.
    if (k >= 1500 && k < 1525) arrival = sim.truth(1525);
    const Nanos mapped = clock.update(k * sim.period_ns, arrival);
    if (k >= 200) max_err = std::max(max_err, std::abs(static_cast<double>(mapped - sim.truth(k))));
  }
  EXPECT_EQ(clock.stats().resets, 0u);
  EXPECT_GE(clock.stats().outliers, 15u);
  EXPECT_LT(max_err, 1.0 * kNsPerMs);
}

TEST(DeviceClock, MapsBeforeAnyObservationAreEmptyAndWarmUpUsesTheMeanOffset) {
  DeviceClock clock;
  EXPECT_FALSE(clock.map(0).has_value());
  EXPECT_EQ(clock.update(1'000, 9'000'000), 9'000'000);
  EXPECT_FALSE(clock.warmed_up());
  EXPECT_EQ(*clock.map(2'000), 9'001'000);
  EXPECT_EQ(clock.slope(), 1.0);
}

TEST(StreamClock, WithoutDeviceTimeArrivalIsUsedAndNeverGoesBack) {
  StreamClock clock;
  EXPECT_EQ(clock.map(std::nullopt, 100), 100);
  EXPECT_EQ(clock.map(std::nullopt, 90), 100);
  EXPECT_EQ(clock.map(std::nullopt, 130), 130);
}

TEST(CounterUnwrapper, ExtendsSixteenAndThirtyTwoBitCountersAcrossWraps) {
  core::CounterUnwrapper<16> c16;
  EXPECT_EQ(c16.unwrap(65'534), 65'534);
  EXPECT_EQ(c16.unwrap(65'535), 65'535);
  EXPECT_EQ(c16.unwrap(2), 65'538);
  EXPECT_EQ(c16.unwrap(1), 65'537);  // a small step back stays a step back
  core::CounterUnwrapper<32> c32;
  EXPECT_EQ(c32.unwrap(0xFFFF'FFF0u), 0xFFFF'FFF0LL);
  EXPECT_EQ(c32.unwrap(0x10u), 0x1'0000'0010LL);
  EXPECT_EQ(core::glove_ticks_to_ns(115'200), kNsPerSec);
  EXPECT_EQ(core::glove_ticks_to_ns(1), 8'680);  // 8.68 µs a tick (truncated)
}

}  // namespace
}  // namespace graspd::fusion
