// What a clip's CyberGlove start-up exchange (RawChunk.startup, CLIP_FORMAT.md) says of the record format the glove
// then streamed: the driver asked `?N` (sensors reported) and set `U` (status byte), `D` (timestamp), or went
// high-resolution (`1eu`, `1S`). Clip replay decodes with it when the header's device options do not say, which is
// the case for clips graspd and `graspctl session` record (the header names the port, not the negotiated format).
// Pure; reads the commands with the argument lengths of docs/device-cyberglove.md and stops at the first it does
// not know.
#pragma once

#include <optional>

#include "recorder/clip_replay_walk.hpp"

namespace graspd::recorder {

struct GloveStartupFormat {
  std::optional<int> sensors;     // the `?N` answer (else an `N n` command, else the `?S` answer)
  std::optional<bool> timestamp;  // the last `D b`
  std::optional<bool> status;     // the last `U b`
  bool hires = false;             // `1eu` / `1S` were sent
  bool any() const { return sensors || timestamp || status || hires; }
};

// From the glove's start-up copies in the clip; empty (any() false) when it carries none.
GloveStartupFormat glove_format_from_startup(const ClipContents& clip);

}  // namespace graspd::recorder
