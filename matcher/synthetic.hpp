// Synthetic grasp motion for tests and benchmarks: arms that move by a random walk with momentum in joint
// space (so tags cluster along trajectories, as real clips do), hands that close as the reach ends.
#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "matcher/tagger.hpp"

namespace graspd::matcher {

struct SyntheticParams {
  std::size_t frames_per_clip = 600;  // 5 s at 120 Hz
  std::uint32_t interval = 10;
  std::size_t hand_angles = 22;
  bool keypoints = false;
  std::optional<ObjectBox> object;  // given: every tag gets its context against this object
};

// One clip: `frames` fused frames of a reach toward one of four object angles (attempt-dependent noise).
ClipFrames synthetic_clip(std::mt19937_64& rng, const std::string& id, int angle_deg, const SyntheticParams& p);

// About `count` tags from as many synthetic clips as it takes (ids "S%02d-a%02d-t%02d-c%05d"), deterministic in seed.
std::vector<Tag> synthetic_tags(std::size_t count, std::uint64_t seed, const SyntheticParams& p = {});

// Arm components near a tag: Gaussian noise on each component, relative to its length (for queries).
ArmComponents perturbed_arm(std::mt19937_64& rng, const Tag& near, double noise);

}  // namespace graspd::matcher
