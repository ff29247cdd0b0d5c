// The CyberGlove record → core::GloveSample conversion (sample.hpp).
#include "drivers/cyberglove/sample.hpp"

#include <algorithm>

namespace graspd::drivers::cyberglove {

core::GloveSample to_core_sample(const Record& r, core::Nanos host_ns, std::optional<core::Nanos> device_ns) {
  core::GloveSample s;
  s.host_ns = host_ns;
  s.device_ns = device_ns;
  s.ticks = r.ticks;
  if (r.status) s.status = r.status_byte;
  s.sensors = static_cast<std::uint8_t>(std::min<std::size_t>(r.count, core::kMaxGloveSensors));
  std::copy_n(r.raw.begin(), s.sensors, s.raw.begin());
  return s;
}

std::optional<core::Nanos> RecordClock::device_ns(const Record& r) {
  if (r.ticks) return ticks_.to_ns(*r.ticks);
  if (hires_) return timecode_.to_ns(r.timecode);
  return std::nullopt;
}

}  // namespace graspd::drivers::cyberglove
