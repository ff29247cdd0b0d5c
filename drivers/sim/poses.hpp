// Calibration poses held on request: the simulated subject stops its trials and holds the null pose, the flat
// hand or the fist (what `graspctl calibrate` asks for), or goes back to its reach-and-grasp trials. One switch,
// set from any thread, read by both emulators' sample makers.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string_view>
#include <vector>

#include "core/kinematics.hpp"
#include "core/time.hpp"
#include "drivers/sim/grasp_hand.hpp"
#include "drivers/sim/session.hpp"

namespace graspd::drivers::sim {

// reach: the trials (from their start at the moment of the switch). null_pose: every arm joint at 0 (the
// exoskeleton reads its offsets), hand relaxed as at rest. flat, fist: arm in the trials' rest pose, every glove
// sensor at the subject's flat_raw / fist_raw.
enum class HeldPose { reach, null_pose, flat, fist };

const char* to_string(HeldPose pose);
// "reach", "null", "flat", "fist" (the words of `emulate subject --poses`); nullopt for anything else.
std::optional<HeldPose> parse_held_pose(std::string_view word);

// What the subject does at session time t_ns under a pose switch: the arm's joint angles and the continuous
// glove values. With `pose` = reach, the trials played from `since_ns` (session time of the switch).
struct PoseSample {
  core::ArmAngles arm;
  GloveRaw glove_raw{};
};
PoseSample pose_sample(const TrialSequence& sequence, HeldPose pose, core::Nanos since_ns, core::Nanos t_ns);

class PoseSwitch {
 public:
  struct State {
    HeldPose pose = HeldPose::reach;
    core::Nanos since_ns = 0;  // session time from which this pose holds
  };
  PoseSwitch() = default;
  explicit PoseSwitch(State initial) : state_(initial) {}
  void set(HeldPose pose, core::Nanos session_ns);
  State get() const;

 private:
  mutable std::mutex mutex_;
  State state_;
};

}  // namespace graspd::drivers::sim
