// The Gypsy frame → core::ExoSample conversion (sample.hpp).
#include "drivers/gypsy/sample.hpp"

#include <algorithm>

namespace graspd::drivers::gypsy {

core::ExoSample FrameClock::sample(const Frame& f, core::Nanos host_ns) {
  core::ExoSample s;
  s.host_ns = host_ns;
  s.counter = f.counter;
  s.device_ns = unwrap_.unwrap(f.counter) * core::kNsPerSec / rate_hz_;
  s.flags = f.flags;
  if (f.gyro_present) s.gyro = f.gyro_centi_dps;
  s.channels = static_cast<std::uint8_t>(std::min<std::size_t>(f.channel_count, core::kMaxExoChannels));
  std::copy_n(f.channels.begin(), s.channels, s.raw.begin());
  return s;
}

}  // namespace graspd::drivers::gypsy
