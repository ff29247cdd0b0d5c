// Time in graspd: int64 nanoseconds on the host's CLOCK_MONOTONIC, and an injectable clock so timeouts are testable.
#pragma once

#include <cstdint>

namespace graspd::core {

using Nanos = std::int64_t;  // nanoseconds; never a double for time

inline constexpr Nanos kNsPerUs = 1'000;
inline constexpr Nanos kNsPerMs = 1'000'000;
inline constexpr Nanos kNsPerSec = 1'000'000'000;

// Host CLOCK_MONOTONIC in nanoseconds.
Nanos monotonic_now_ns();

// A source of host time. Drivers and the server take one so tests can drive time by hand.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual Nanos now_ns() const = 0;
};

// CLOCK_MONOTONIC.
class MonotonicClock final : public Clock {
 public:
  Nanos now_ns() const override { return monotonic_now_ns(); }
  static MonotonicClock& instance();
};

// A clock that only moves when told to.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(Nanos start_ns = 0) : now_(start_ns) {}
  Nanos now_ns() const override { return now_; }
  void set(Nanos t_ns) { now_ = t_ns; }
  void advance(Nanos dt_ns) { now_ += dt_ns; }

 private:
  Nanos now_;
};

}  // namespace graspd::core
