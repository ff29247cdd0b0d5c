// The load tool's move trees: the synthetic worst case (matcher::synthetic_tags, random walks far from the live
// motion) or a tree of the simulated subject's own clips (other trials than the live ones), made offline the way
// graspd would record them: the devices' bytes (drivers::sim offline streams, drifting clocks and jitter), the
// devices' codecs, fusion, then the tagger's rule (a tag every `interval` frames with a whole next frame).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/subject.hpp"
#include "drivers/sim/reach.hpp"
#include "matcher/tag.hpp"

namespace graspd::bench {

struct SimTreeInput {
  core::Subject subject;
  drivers::sim::GraspObject object;
  std::size_t tags = 100000;                 // exactly this many (the last clip may be cut short), before the
                                             // builder leaves out identical ones
  std::uint32_t interval = 10;               // frames between tags
  double glove_rate_hz = 120.0;              // as graspd's glove runs in the load
  std::vector<std::uint64_t> live_seeds;     // trial seeds the live devices play: never in the tree
};

struct SimTreeTags {
  std::vector<matcher::Tag> tags;
  std::size_t clips = 0;                     // trials tagged
  std::size_t sessions = 0;                  // simulated sessions (4 angles × attempts each)
  std::uint64_t stale_frames = 0;            // fused frames without an arm (no tag there)
  std::uint64_t rejected_bytes = 0;          // what the codecs rejected (0 for the simulator's own bytes)
};

// Throws std::runtime_error naming the step (subject, session, fusion) when the simulation cannot be made.
SimTreeTags sim_tree_tags(const SimTreeInput& input);

}  // namespace graspd::bench
