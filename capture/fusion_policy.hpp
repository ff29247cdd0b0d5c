// The one fusion policy of every front end (graspd, graspctl session, graspctl fuse): live frames and predictions
// fuse at once (the lowest latency: the arm is usually extrapolated by up to one exoskeleton period, and flagged),
// recorded frames wait up to recorded_delay_ns for the arm so that it is interpolated. The pipeline runs a second
// fuser for the recorded frames only while something records them; the wait is written in every clip header
// (ClipHeader.fuse_delay_ns), and clip replay fuses with the recorded value.
#pragma once

#include "core/time.hpp"
#include "fusion/fuser.hpp"
#include "recorder/clip_replay.hpp"

namespace graspd::capture {

struct FusionPolicy {
  // Both fusers' options; max_delay_ns is the live wait (0: fuse at once).
  fusion::FuserOptions fuser;
  // Recorded frames' wait for the arm (recorder::kRecordedFuseDelayNs, 40 ms: > one 120 Hz exoskeleton period
  // plus a USB adapter's 16 ms batching).
  core::Nanos recorded_delay_ns = recorder::kRecordedFuseDelayNs;

  fusion::FuserOptions live() const { return fuser; }
  fusion::FuserOptions recorded() const {
    fusion::FuserOptions o = fuser;
    o.max_delay_ns = recorded_delay_ns;
    return o;
  }
};

}  // namespace graspd::capture
