// The one conversion between fusion's FusedFrame and the clip's storage record, graspd.v1.ClipFrame, each way.
// ClipFrame is the storage record on purpose, not graspd.v1.FusedFrame (the clients' stream message): packed
// flat doubles, no stream-only fields (dropped_before), and a schema versioned with the clip format so the
// client protocol can change without touching recorded clips (recorder/CLIP_FORMAT.md "ClipFrame"). Pure.
#pragma once

#include <cstddef>

#include "fusion/fuser.hpp"
#include "graspd/v1/clip.pb.h"

namespace graspd::recorder {

// A fused frame as a clip record: t_ns, the arm and hand keypoints as x,y,z triples, the first `sensors` joint
// angles, cf and stale. arrival_ns, extrapolated and the arm's joint angles are not stored.
v1::ClipFrame to_clip_frame(const fusion::FusedFrame& frame, std::size_t sensors);

// A clip record back as a fused frame: what to_clip_frame stored; arrival_ns = t_ns (a clip does not keep it);
// a point with fewer than 3 stored values, and angles past the stored ones, are 0. Never fails.
fusion::FusedFrame from_clip_frame(const v1::ClipFrame& frame);

}  // namespace graspd::recorder
