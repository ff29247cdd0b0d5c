// The default replay sleeper: sleeps the calling thread.
#include "drivers/transport/replay_timing.hpp"

#include <chrono>
#include <thread>

namespace graspd::drivers::transport {

Sleeper thread_sleeper() {
  return [](core::Nanos ns) {
    if (ns > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(ns));
  };
}

}  // namespace graspd::drivers::transport
