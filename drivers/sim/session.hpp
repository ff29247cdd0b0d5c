// A simulated session: a subject's trials played back to back on one timeline (optionally looping), and the
// emulated device clocks that read that timeline (drift in ppm). Pure: time is an argument.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/result.hpp"
#include "core/subject.hpp"
#include "core/time.hpp"
#include "drivers/sim/reach.hpp"

namespace graspd::drivers::sim {

// A device oscillator that runs fast by drift_ppm: device time = true time × (1 + drift_ppm·10⁻⁶), both counted
// from the session's start.
struct DeviceClockModel {
  double drift_ppm = 0.0;
  core::Nanos device_ns(core::Nanos true_ns) const;
  core::Nanos true_ns(core::Nanos device_ns) const;
};

// The lab protocol: 4 angles (0, 30, 60, 90) × `attempts` each, angle-major, each attempt with its own seed.
std::vector<TrialSpec> protocol_trials(const GraspObject& object, int attempts, std::uint64_t seed);

// The simulated protocol's default objects (box extents dx, dy, dz, metres), thin to large: a 2.5 cm handle (its
// power grasp closes to a fist-like cf < 0.1), a 6 cm box and a 9 cm box (the hand stays open wider). A session
// takes one of them (`sim dataset` gives each subject one in turn; `emulate subject` object_for's 6 cm box).
std::vector<core::Vec3> default_object_sizes();

// The grasp margin of a simulated object with these extents, as matcher/PARAMETERS.md found them: 0.10 m round a
// handle (height >= 2.5 × its width: held in a fist, the wrist stops a hand's breadth from it), none for a box.
double default_grasp_margin_m(const core::Vec3& size_m);

struct SessionSample {
  GroundTruth truth;
  std::size_t trial = 0;            // index into trials()
  core::Nanos trial_start_ns = 0;   // session time at which this trial started (this pass)
};

class TrialSequence {
 public:
  static core::Result<TrialSequence> create(const core::Subject& subject, const SubjectStyle& style,
                                            const std::vector<TrialSpec>& specs, bool loop);
  // Ground truth at session time t_ns (≥ 0). Past the end: the last trial's final rest, or (looping) from the
  // start again.
  SessionSample at(core::Nanos t_ns) const;
  core::Nanos pass_duration_ns() const { return starts_.empty() ? 0 : starts_.back(); }
  const std::vector<ReachTrial>& trials() const { return trials_; }
  core::Nanos trial_start_ns(std::size_t i) const { return starts_[i]; }
  const core::Subject& subject() const { return subject_; }
  bool loops() const { return loop_; }

 private:
  core::Subject subject_;
  std::vector<ReachTrial> trials_;
  std::vector<core::Nanos> starts_;  // start of each trial, then the end of the pass
  bool loop_ = false;
};

}  // namespace graspd::drivers::sim
