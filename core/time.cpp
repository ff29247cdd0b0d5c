// CLOCK_MONOTONIC access for the rest of graspd.
#include "core/time.hpp"

#include <ctime>

namespace graspd::core {

Nanos monotonic_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<Nanos>(ts.tv_sec) * kNsPerSec + ts.tv_nsec;
}

MonotonicClock& MonotonicClock::instance() {
  static MonotonicClock clock;
  return clock;
}

}  // namespace graspd::core
