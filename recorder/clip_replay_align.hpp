// Which re-fused frame is which stored frame, in clip replay's comparison. Both lists hold one fused frame per glove
// sample, in sample order, so the k-th stored and the k-th re-fused frame come from the same glove sample unless a
// frame is missing on one side (at the clip's ends: samples on either side of the take's first and last raw chunk;
// inside: a real loss). Neither ClipFrame nor fusion::FusedFrame carries the sample's identity (sequence or device
// ticks), so the order is the identity and frame times only say where frames are missing. Pure.
//
// The pairing is the order-keeping alignment of least cost, where
//   a pair costs |Δt| of its two frame times, counted up to one period (at a period or more, time cannot say which
//   sample a frame is), and is not considered at all beyond kMaxPairPeriods periods;
//   a frame left unpaired costs one period within `edge_frames` of its list's ends, ten periods inside.
// So the offset between the lists changes only where the times really say a frame is missing: leaving one frame
// unpaired inside costs as much as pairing ten frames a whole period apart. A single frame's jitter, or the first
// frames of a replay whose cold clock fit puts them a period or more late (a loaded host: the arrival jitter passes
// half a period, or the reader stalled and a burst of records arrived together), do not move the pairing onto the
// neighbouring sample, as pairing by nearest time within half a period did. The limit, by the cold-fit model in
// tests/unit/recorder/test_clip_replay_pairing.cpp: a reader stalled 45 ms on the take's first glove record holds;
// at about 50 ms some 30 frames lie nearer the next sample's time than their own and the pairing gives way there.
// A real loss inside the clip, one frame or several, is left unpaired where it is; fewer than ten frames before the
// end it may be paired one sample off instead, which the fields then report from that frame on. The period is the
// median step of the stored times (of the re-fused ones when fewer than two are stored).
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "core/time.hpp"

namespace graspd::recorder {

inline constexpr core::Nanos kMaxPairPeriods = 10;

struct FrameAlignment {
  core::Nanos period_ns = 0;                               // what the costs were measured in
  std::vector<std::pair<std::size_t, std::size_t>> pairs;  // (stored, re-fused) indices, both increasing
};

// Times in frame order (non-decreasing, as fusion's clocks make them); empty lists give no pairs.
FrameAlignment align_frames(const std::vector<core::Nanos>& stored_ns, const std::vector<core::Nanos>& replayed_ns,
                            std::size_t edge_frames);

}  // namespace graspd::recorder
