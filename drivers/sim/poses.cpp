// Calibration poses held on request (see poses.hpp).
#include "drivers/sim/poses.hpp"

#include <algorithm>

namespace graspd::drivers::sim {

const char* to_string(HeldPose pose) {
  switch (pose) {
    case HeldPose::reach: return "reach";
    case HeldPose::null_pose: return "null";
    case HeldPose::flat: return "flat";
    case HeldPose::fist: return "fist";
  }
  return "?";
}

std::optional<HeldPose> parse_held_pose(std::string_view word) {
  for (HeldPose p : {HeldPose::reach, HeldPose::null_pose, HeldPose::flat, HeldPose::fist}) {
    if (word == to_string(p)) return p;
  }
  return std::nullopt;
}

PoseSample pose_sample(const TrialSequence& sequence, HeldPose pose, core::Nanos since_ns, core::Nanos t_ns) {
  PoseSample out;
  const core::GloveCalibration& glove = sequence.subject().glove;
  if (pose == HeldPose::reach) {
    const SessionSample s = sequence.at(std::max<core::Nanos>(t_ns - since_ns, 0));
    out.arm = s.truth.arm;
    out.glove_raw = s.truth.glove_raw;
    return out;
  }
  const GroundTruth rest = sequence.at(0).truth;  // the first trial's rest: arm and relaxed hand
  out.arm = pose == HeldPose::null_pose ? core::ArmAngles{} : rest.arm;
  out.glove_raw = rest.glove_raw;
  if (pose == HeldPose::flat || pose == HeldPose::fist) {
    const std::vector<double>& raw = pose == HeldPose::flat ? glove.flat_raw : glove.fist_raw;
    std::copy_n(raw.begin(), std::min(raw.size(), out.glove_raw.size()), out.glove_raw.begin());
  }
  return out;
}

void PoseSwitch::set(HeldPose pose, core::Nanos session_ns) {
  std::lock_guard lock(mutex_);
  state_ = State{pose, session_ns};
}

PoseSwitch::State PoseSwitch::get() const {
  std::lock_guard lock(mutex_);
  return state_;
}

}  // namespace graspd::drivers::sim
