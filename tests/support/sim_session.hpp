// For tests that drive the simulated subject on a rig: a quick session of one trial per angle, at a pace the test
// sets, reproducible from one seed.
#pragma once

#include <cstdint>
#include <vector>

#include "core/result.hpp"
#include "core/subject.hpp"
#include "drivers/sim/session.hpp"

namespace graspd::testing {

// A reach-and-grasp of the default object for each angle in `angles`, each trial's seed drawn in turn from `seed`,
// the object on the subject's own side (mirrored in x for a left hand), moving as `style` says; played once, or
// over and over with `loop`.
inline core::Result<drivers::sim::TrialSequence> one_trial_per_angle(const core::Subject& subject,
                                                                     const drivers::sim::SubjectStyle& style,
                                                                     const std::vector<int>& angles,
                                                                     std::uint64_t seed, bool loop) {
  std::vector<drivers::sim::TrialSpec> specs;
  drivers::sim::SimRandom rng(seed);
  for (int angle : angles) {
    drivers::sim::TrialSpec s;
    s.angle_deg = angle;
    s.seed = rng.next_u64();
    if (subject.hand == core::Hand::left) s.object.center_m.x = -s.object.center_m.x;
    specs.push_back(s);
  }
  return drivers::sim::TrialSequence::create(subject, style, specs, loop);
}

}  // namespace graspd::testing
