// The offline tagger (paper §3.3): every `interval` frames of a clip becomes a tag with the arm components,
// convergence factor and handshape of that frame.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "matcher/tag.hpp"

namespace graspd::matcher {

// One fused frame as the tagger needs it (the recorder's clips will be adapted to this).
struct ClipFrame {
  ArmPositions arm;   // lab-frame shoulder, elbow, wrist (metres)
  double cf = 0.0;    // convergence factor of the frame's handshape
  Handshape hand;
};

struct ClipFrames {
  std::string clip;   // clip id, e.g. "S01-a30-t04"
  std::vector<ClipFrame> frames;
};

// Tags at frames 0, interval, 2·interval, … that have a next frame (velocity = w(i+1) − w(i) needs it).
std::vector<Tag> tag_clip(const ClipFrames& clip, std::uint32_t interval = 10);
// The same for a clip whose frames may lack an arm (nullopt: a stale frame): a frame at 0, interval, … is tagged
// only when it and the next frame both have one.
std::vector<Tag> tag_frames(const std::string& clip, std::span<const std::optional<ClipFrame>> frames,
                            std::uint32_t interval = 10);

}  // namespace graspd::matcher
