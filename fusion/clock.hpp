// Device clock → host clock: a least-squares line fitted with exponential forgetting (as Lab Streaming Layer
// dejitters against the sample index), never going backwards, following drift and surviving device resets.
//
// Each observation is (device_ns, host arrival ns). The fit host ≈ y0 + my + slope·(device − x0 − mx) is kept as
// exponentially weighted means and co-moments about the running means (West's update), in long double relative to
// the first observation, so int64 nanoseconds keep their precision over days. Arrival jitter averages out over
// the window (≈ 1/(1 − forgetting) samples); drift shows up as slope − 1 and is followed as the window slides.
// A device time that steps back, or `reset_after` consecutive observations whose residuals exceed `outlier_ns`
// and agree with each other (within outlier_ns / 2: one new offset, not a burst of late arrivals), restarts the
// fit (a device reset or reconnect); other outliers are left out of the fit and mapped by the old line, or at
// their arrival time when the old line would put them after it.
// Mapped times never decrease: each is at least the previous one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "core/time.hpp"

namespace graspd::fusion {

struct ClockOptions {
  double forgetting = 0.998;            // weight kept per observation (window ≈ 500 samples, 5 s at 100 Hz)
  std::size_t warmup = 10;              // observations before the slope is fitted (1.0 until then)
  double max_drift = 0.005;             // |slope − 1| is clamped to this (5000 ppm)
  core::Nanos outlier_ns = 50 * core::kNsPerMs;  // residual beyond which an observation is not fitted
  std::size_t reset_after = 5;          // consecutive outliers that mean the device clock stepped
};

struct ClockStats {
  std::uint64_t observations = 0;
  std::uint64_t outliers = 0;  // observations left out of the fit
  std::uint64_t resets = 0;    // fit restarts (device time stepped back, or persistent outliers)
  std::uint64_t held = 0;      // mapped times raised to keep the output monotonic
};

class DeviceClock {
 public:
  explicit DeviceClock(ClockOptions options = {}) : options_(options) {}

  // Adds an observation and returns its device time mapped onto the host clock (monotonic).
  core::Nanos update(core::Nanos device_ns, core::Nanos host_ns);
  // The current line at device_ns without adding an observation (no monotonic clamp); empty before any.
  std::optional<core::Nanos> map(core::Nanos device_ns) const;

  double slope() const;  // host ns per device ns (1 + drift)
  bool warmed_up() const { return fitted_ >= options_.warmup; }
  const ClockStats& stats() const { return stats_; }
  void reset();

 private:
  long double predict(long double x) const;  // fitted host time, relative to y0_, at x relative to x0_
  void restart(core::Nanos device_ns, core::Nanos host_ns);
  void add(long double x, long double y);
  bool note_outlier(long double residual);

  ClockOptions options_;
  ClockStats stats_;
  bool started_ = false;
  core::Nanos x0_ = 0, y0_ = 0;  // first observation of the current fit
  core::Nanos last_device_ns_ = 0;
  std::optional<core::Nanos> last_out_;
  long double w_ = 0, mx_ = 0, my_ = 0, cxx_ = 0, cxy_ = 0;
  std::size_t fitted_ = 0;
  std::size_t outlier_run_ = 0;
  long double run_min_ = 0, run_max_ = 0;  // residuals of the current outlier run
};

// Maps a stream's samples to host time: device time through a DeviceClock when the sample has one, else its
// arrival time as is (a glove without the timestamp option). Keeps the last mapped time monotonic either way.
class StreamClock {
 public:
  explicit StreamClock(ClockOptions options = {}) : clock_(options) {}
  core::Nanos map(std::optional<core::Nanos> device_ns, core::Nanos host_ns);
  const DeviceClock& device_clock() const { return clock_; }

 private:
  DeviceClock clock_;
  std::optional<core::Nanos> last_;
};

}  // namespace graspd::fusion
