// A Gypsy frame as the core sample that fusion takes: the one frame → core::ExoSample conversion, used by the
// driver, the offline simulator, clip replay and `graspctl fuse`. At most core::kMaxExoChannels channels are kept;
// device time is the unwrapped 16-bit frame counter × the nominal frame period.
#pragma once

#include "core/samples.hpp"
#include "core/time.hpp"
#include "drivers/gypsy/codec.hpp"

namespace graspd::drivers::gypsy {

// One stream's frames as samples (the counter unwrapped across them). One per stream, made anew when it starts
// again (a new clip); a driver keeps one across reopens, as the suit's counter runs on.
class FrameClock {
 public:
  explicit FrameClock(int nominal_rate_hz = 120) : rate_hz_(nominal_rate_hz < 1 ? 1 : nominal_rate_hz) {}
  core::ExoSample sample(const Frame& frame, core::Nanos host_ns);

 private:
  int rate_hz_;
  core::CounterUnwrapper<16> unwrap_;
};

}  // namespace graspd::drivers::gypsy
