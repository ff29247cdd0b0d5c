// A clip's raw stream of one device as a graspd capture file (docs/capture-files.md: `# graspd-capture 1`, the options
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

// nullopt when the clip has no raw chunk of `device`. Capture times count from origin_ns (use earliest_raw_ns so
// two captures line up); the header carries the device's name, port and transport, and every option the clip
// header recorded for it.
//
// A clip that carries start-up exchanges (RawChunk.startup, recorded before the take) gets them as the capture's
// opening exchange: every capture of the clip opens with a lead of startup_lead_ns, the device's exchange plays
// in it with its recorded spacing and ends kStartupGapNs before the take's stream, and the stream follows at its
// recorded times. `# host_start_ns:` is origin_ns − lead, so a stream line's host time is still host_start_ns +
// its seconds; `# startup:` says how many chunks were moved and when they were recorded. Without start-up copies
// the lead is 0 and the capture holds the take's chunks alone, at their recorded times. CAN (candump) output holds
// the device→host frames of the take only.
std::optional<DeviceCapture> device_capture(const ClipContents& clip, v1::ClipDevice device, core::Nanos origin_ns);

inline constexpr core::Nanos kStartupGapNs = 10 * core::kNsPerMs;  // between the start-up and the take's stream

// The earliest host time of the take's raw chunks (start-up copies excluded unless the clip holds nothing else;
// 0 when there is none).
core::Nanos earliest_raw_ns(const ClipContents& clip);
// The longest start-up exchange of the clip's devices plus kStartupGapNs (0 when the clip carries none).
core::Nanos startup_lead_ns(const ClipContents& clip);

}  // namespace graspd::recorder
