// Test fixtures for SessionRecorder tests: the S01 plan with one angle, and a feed of both devices' raw chunks and
// fused frames every 10 ms (about 20 KiB of clip a second), the wrist still or moving along x.
#pragma once

#include <cstdint>

#include "core/time.hpp"
#include "recorder/session.hpp"

namespace graspd::recorder::testing {

// S01, object "cup" at (0.45, 0, 0.95) m, 8 × 8 × 12 cm, angle 0°, `attempts` attempts.
SessionPlan session_plan_of(std::uint32_t attempts);

struct SessionFeed {
  bool glove = true;         // false: the exoskeleton's chunks only (no glove chunk, no fused frame)
  double wrist_x_m = 0.3;    // where the wrist is; moved by speed_mps along x every frame
  double speed_mps = 0.0;
};

// Feeds [from_ns, to_ns) every 10 ms; `feed.wrist_x_m` is where the wrist ended up.
void feed_session(SessionRecorder& rec, core::Nanos from_ns, core::Nanos to_ns, SessionFeed& feed);
inline void feed_session(SessionRecorder& rec, core::Nanos from_ns, core::Nanos to_ns, bool glove = true) {
  SessionFeed f;
  f.glove = glove;
  feed_session(rec, from_ns, to_ns, f);
}

}  // namespace graspd::recorder::testing
