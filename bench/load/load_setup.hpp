// What one graspd_load run serves: the motion its devices play, the session's one object and the move tree
// file graspd loads, for --tree synthetic (the worst case) or --tree sim (the simulated subject and a tree
// of its own clips).
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "core/geometry.hpp"
#include "drivers/sim/session.hpp"
#include "load_motion.hpp"

namespace graspd::bench {

struct LoadObject {
  std::string name;
  core::Vec3 center_m, size_m;
  double margin_m = 0.0;  // grasp margin: the zones use the box grown by it (SetObject.margin_m)
};

struct LoadSetup {
  std::unique_ptr<drivers::sim::TrialSequence> live;  // --tree sim: the trials the devices play (motion reads it)
  std::unique_ptr<LoadMotion> motion;
  LoadObject object;
  std::string tree_path;  // in the work directory, made by this run (nothing is cached between runs)
};

// The Gypsy's raised-cosine reach, the glove emulator's own cycle, a 0.3 m box and matcher::synthetic_tags
// (seed 42). Throws std::runtime_error naming the step.
LoadSetup synthetic_setup(const std::string& work_dir, std::size_t tags);

// The subject of `subject_file` (the file graspd fuses with) doing `graspctl emulate subject`'s protocol with
// its default object (sim::object_for: 4 angles × 3 attempts, seed 1, looping) with the README demo's grasp
// margin (kSimGraspMargin_m), so that the wrist passes through the far, near and inside zones, and a tree of `tags`
// tags from simulated clips of other trials of that subject and object. Prints how long making and building took.
// Throws std::runtime_error naming the step.
// The demo's margin round the 6 × 6 × 12 cm box (scripts/demo.sh): without it the wrist never comes within 1.5×
// the box and every prediction is in the far zone (bench/RESULTS.md, 2026-12-13 09:35–09:53 UTC).
inline constexpr double kSimGraspMargin_m = 0.10;

LoadSetup sim_setup(const std::string& work_dir, std::size_t tags, const std::string& subject_file);

}  // namespace graspd::bench
