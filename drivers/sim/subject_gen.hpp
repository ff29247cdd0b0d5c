// Simulated subjects for bundled data: segment lengths, shoulder position, exoskeleton trims and glove
// calibration varied around a typical adult (tests/fixtures/subjects/S01.toml), plus a movement style.
#pragma once

#include <cstdint>

#include "core/result.hpp"
#include "core/subject.hpp"
#include "drivers/sim/reach.hpp"

namespace graspd::drivers::sim {

struct SimulatedSubject {
  core::Subject subject;  // validated (core::validate_subject)
  SubjectStyle style;
  GraspObject object;     // where this subject's object stands (in reach at every angle)
};

// Subject number `index` (id "P01", "P02", …) of a dataset with seed `seed`: a right-handed subject with a
// 22-sensor glove and the 7-channel arm map; every value derived from (seed, index) only.
core::Result<SimulatedSubject> make_simulated_subject(int index, std::uint64_t seed);

// An object for `subject`: 0.40 m in front of the shoulder, 0.25 m below it and 0.06 m toward the midline
// (mirrored for a left hand), a 6 × 6 × 12 cm box unless `size_m` says otherwise, with the size's
// default_grasp_margin_m.
GraspObject object_for(const core::Subject& subject, const core::Vec3& size_m = {0.06, 0.06, 0.12});

}  // namespace graspd::drivers::sim
