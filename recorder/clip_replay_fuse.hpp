// Replay, fusion side: a take's decoded samples through one Fuser in arrival order, as the recorder fused them,
// with the Fuser's device→host clock fits first started as warm as the recorder's were (clip_replay_clock.hpp).
#pragma once

#include "core/result.hpp"
#include "core/subject.hpp"
#include "fusion/fuser.hpp"
#include "recorder/clip_replay_clock.hpp"
#include "recorder/clip_replay_devices.hpp"

namespace graspd::recorder {

struct FusedTake {
  std::vector<fusion::FusedFrame> frames;
  fusion::FuserStats stats;  // of the take's samples and frames (the prior observations are not counted)
  ReplayClocks clocks;
};

// warm_clocks false: both fits start at the take's first samples. Fails only when the subject makes no Fuser.
core::Result<FusedTake> fuse_take(const ClipContents& clip, const DecodedDevices& decoded, const core::Subject& subject,
                                  const fusion::FuserOptions& options, bool warm_clocks);

}  // namespace graspd::recorder
