// Replay pacing: the default sleeper (sleeps the calling thread) and the wait for a recorded item to come due.
#include "drivers/transport/replay_timing.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

namespace graspd::drivers::transport {

Sleeper thread_sleeper() {
  return [](core::Nanos ns) {
    if (ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(ns));
  };
}

bool wait_until_due(const core::Clock& clock, const Sleeper& sleep, const ReplayOptions& options, core::Nanos start_ns,
                    core::Nanos rel_ns, core::Nanos timeout_ns) {
  const auto due = start_ns + static_cast<core::Nanos>(static_cast<double>(rel_ns) / options.speed);
  const core::Nanos wait = due - clock.now_ns();
  if (wait <= 0) return true;
  const core::Nanos budget = timeout_ns < 0 ? wait : std::min(wait, timeout_ns);
  if (budget > 0) sleep(budget);
  return due <= clock.now_ns();
}

}  // namespace graspd::drivers::transport
