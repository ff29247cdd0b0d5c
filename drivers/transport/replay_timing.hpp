// How replays pace recorded traffic: at the recorded times (optionally scaled) or as fast as possible, and the
// sleep they use (injectable, so tests with a FakeClock advance the clock instead of sleeping).
#pragma once

#include <functional>

#include "core/time.hpp"

namespace graspd::drivers::transport {

enum class ReplayPacing { fast, timed };

// Sleeps for ns nanoseconds (ns > 0). The default sleeps the thread; tests pass one that advances a FakeClock.
using Sleeper = std::function<void(core::Nanos ns)>;
Sleeper thread_sleeper();

struct ReplayOptions;

// Timed pacing of one recorded item: sleeps (through `sleep`, at most timeout_ns when that is >= 0) until
// start_ns + rel_ns / speed. True when the item is due; false when the timeout ran out first.
bool wait_until_due(const core::Clock& clock, const Sleeper& sleep, const ReplayOptions& options, core::Nanos start_ns,
                    core::Nanos rel_ns, core::Nanos timeout_ns);

struct ReplayOptions {
  ReplayPacing pacing = ReplayPacing::fast;
  double speed = 1.0;            // timed: 2.0 plays twice as fast; must be > 0
  core::Nanos host_base_ns = 0;  // added to the recorded times to make IoResult/CanFrame host_ns
  // ReplayTransport only: a device→host chunk that follows host→device chunks in the capture is held back until
  // the driver has written as many bytes as those chunks hold (an in-process ReplayPeer: the device answers
  // only when commanded; reads meanwhile wait their timeout through the sleeper and time out).
  bool gate_on_writes = false;
};

}  // namespace graspd::drivers::transport
