// A CyberGlove record as the core sample that fusion takes: the one record → core::GloveSample conversion, used by
// the driver, the offline simulator, clip replay and `graspctl fuse`. At most core::kMaxGloveSensors values are
// kept; device time comes from the record's 115200 Hz ticks (the D option) or, on a hi-res stream, its time code.
#pragma once

#include <optional>

#include "core/samples.hpp"
#include "core/time.hpp"
#include "drivers/cyberglove/codec.hpp"
#include "drivers/cyberglove/timecode.hpp"

namespace graspd::drivers::cyberglove {

// The record's values, status and ticks, stamped with its arrival (host_ns) and device time.
core::GloveSample to_core_sample(const Record& record, core::Nanos host_ns, std::optional<core::Nanos> device_ns);

// Device time of one stream's records: unwrapped ticks when the record carries them, else the hi-res time code
// (when `hires`; hires_multiplier is the glove's `1m` setting). One per stream, made anew when the stream starts
// again (a reopen, a new clip).
class RecordClock {
 public:
  explicit RecordClock(bool hires = false, int hires_multiplier = 3) : hires_(hires), timecode_(hires_multiplier) {}
  std::optional<core::Nanos> device_ns(const Record& record);
  // to_core_sample with this stream's device time.
  core::GloveSample sample(const Record& record, core::Nanos host_ns) {
    return to_core_sample(record, host_ns, device_ns(record));
  }

 private:
  bool hires_;
  TickClock ticks_;
  TimecodeClock timecode_;
};

}  // namespace graspd::drivers::cyberglove
