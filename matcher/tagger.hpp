// The offline tagger (paper §3.3): every `interval` frames of a clip becomes a tag with the arm components,
// convergence factor and handshape of that frame.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/time.hpp"
#include "matcher/tag.hpp"
#include "matcher/zones.hpp"

namespace graspd::matcher {

// One fused frame as the tagger needs it (the recorder's clips will be adapted to this).
struct ClipFrame {
  core::Nanos t_ns = 0;  // the frame's time (the context's approach speed needs it)
  ArmPositions arm;   // lab-frame shoulder, elbow, wrist (metres)
  double cf = 0.0;    // convergence factor of the frame's handshape
  Handshape hand;
};

struct ClipFrames {
  std::string clip;   // clip id, e.g. "S01-a30-t04"
  std::vector<ClipFrame> frames;
};

// Tags at frames 0, interval, 2·interval, … that have a next frame (velocity = w(i+1) − w(i) needs it). With the
// clip's object, each tag also gets its context (matcher/context.hpp; from the frame and the next one).
std::vector<Tag> tag_clip(const ClipFrames& clip, std::uint32_t interval = 10, const ObjectBox* object = nullptr);
// The same for a clip whose frames may lack an arm (nullopt: a stale frame): a frame at 0, interval, … is tagged
// only when it and the next frame both have one.
std::vector<Tag> tag_frames(const std::string& clip, std::span<const std::optional<ClipFrame>> frames,
                            std::uint32_t interval = 10, const ObjectBox* object = nullptr);

}  // namespace graspd::matcher
