// A clip's raw stream of one device as a graspd capture file (DESIGN.md: `# graspd-capture 1`, the options
// header, `SECONDS.MICROS DIR HEX` lines), or as a candump log when the device's chunks are CAN frames — so a
// recorded clip becomes a fixture for `graspctl decode` / `fuse` and the replay suites.
#pragma once

#include <optional>
#include <string>

#include "core/time.hpp"
#include "recorder/clip_replay_walk.hpp"

namespace graspd::recorder {

struct DeviceCapture {
  std::string text;       // the whole file
  std::string extension;  // "cap" or "candump"
  std::size_t chunks = 0;
};

// nullopt when the clip has no raw chunk of `device`. Capture times count from origin_ns (use the earliest
// host time over both devices so two captures line up); the header carries `# host_start_ns: origin_ns`, the
// device's name, port and transport, and every option the clip header recorded for it.
std::optional<DeviceCapture> device_capture(const ClipContents& clip, v1::ClipDevice device, core::Nanos origin_ns);

// The earliest host time of any raw chunk (0 when there is none).
core::Nanos earliest_raw_ns(const ClipContents& clip);

}  // namespace graspd::recorder
