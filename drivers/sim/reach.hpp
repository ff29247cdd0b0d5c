// One reach-and-grasp trial of a simulated subject: rest → minimum-jerk reach to a grasp pose beside the object
// (approach direction rotated by the trial's angle about the object's Z axis) with the elbow swivelling and the
// hand opening then closing onto the object's width (the thumb and index touch it at the end of the reach) →
// hold, the fingers first wrapping round the object into a power grasp (how far depends on its size) → return →
// rest. Pure: ground truth is a function of
// time since the trial's start. Joint angles come from IK on core's forward kinematics, so the exoskeleton
// channels, run back through FK, reproduce the planned wrist path.
#pragma once

#include <cstdint>
#include <vector>

#include "core/geometry.hpp"
#include "core/hand_model.hpp"
#include "core/kinematics.hpp"
#include "core/result.hpp"
#include "core/subject.hpp"
#include "core/time.hpp"
#include "drivers/sim/grasp_hand.hpp"
#include "drivers/sim/profiles.hpp"

namespace graspd::drivers::sim {

struct GraspObject {
  core::Vec3 center_m{0.12, -0.40, 1.15};  // lab frame, metres (in front of and below a 1.40 m shoulder)
  core::Vec3 size_m{0.06, 0.06, 0.12};     // axis-aligned box extents dx, dy, dz
  double margin_m = 0.0;  // grasp margin the matcher's zones take (box grown by it); the motion does not use it
};

// How one subject moves (varies between subjects; trials of one subject vary a little around it by seed).
struct SubjectStyle {
  double rest_s = 0.30;            // at rest before the reach (and again after the return)
  double reach_s = 1.00;           // movement time of the reach
  double hold_s = 0.40;            // holding the object
  double return_s = 1.10;          // movement time of the return
  double peak_fraction = 0.65;     // peak aperture at this fraction of the reach
  double peak_margin_m = 0.03;     // peak aperture = grasp width + margin (clamped to the open hand)
  double approach_m = 0.05;        // how far the path bows out against the approach direction
  double lift_m = 0.03;            // how far the path bows upward
  double swivel_deg = 25.0;        // elbow swivel at the grasp (plus 0.2 × the approach angle)
  double pronation_deg = 30.0;     // forearm pronation at the grasp (minus 0.3 × the approach angle)
  double wrist_flexion_deg = -10.0;
  double rest_closure = 0.45;      // relaxed hand at rest (0 = flat, 1 = fist)
  double enclose_s = 0.15;         // after contact, the fingers wrap round the object over this (power grasp;
                                   // 0 = a pure pinch: the hand holds the contact closure)
};

struct TrialSpec {
  GraspObject object;
  int angle_deg = 0;        // 0, 30, 60 or 90 about the object's Z axis
  int attempt = 0;          // 0-based attempt at this angle
  std::uint64_t seed = 1;   // per-trial variation (durations, target, swivel)
};

enum class Phase { rest, reach, hold, ret, rest_after };
const char* to_string(Phase phase);

// Everything known about the subject at one instant.
struct GroundTruth {
  core::Nanos t_ns = 0;          // since the trial's start
  Phase phase = Phase::rest;
  core::ArmAngles arm;           // all 7 arm joint angles, rad
  core::ArmPose pose;            // FK of `arm`: shoulder, elbow, wrist, frames
  core::Vec3 planned_wrist_m;    // the planned (minimum-jerk) wrist position IK solved for
  double swivel_rad = 0.0;
  double closure = 0.0;          // 0 = flat hand, 1 = fist (every glove sensor)
  double enclose = 0.0;          // 0 … 1: how far the hand has gone from contact to the power grasp
  double aperture_m = 0.0;       // thumb tip ↔ index tip
  GloveRaw glove_raw{};          // continuous raw glove values (glove.sensors of them)
  core::Handshape hand_rad{};    // 22 angles (the calibration applied to glove_raw)
  core::HandKeypoints keypoints; // lab frame, through the forearm frame at the wrist
  double cf = 0.0;               // convergence factor of hand_rad (core's hand model, subject's calibration)
};

class ReachTrial {
 public:
  static core::Result<ReachTrial> create(const core::Subject& subject, const SubjectStyle& style,
                                         const TrialSpec& spec);

  core::Nanos duration_ns() const { return duration_ns_; }
  GroundTruth at(core::Nanos t_ns) const;        // clamped to [0, duration]
  core::Vec3 planned_wrist(core::Nanos t_ns) const;
  double planned_swivel(core::Nanos t_ns) const;
  core::Vec3 approach_direction() const { return approach_; }  // unit, horizontal: the way the hand moves in
  core::Vec3 rest_wrist() const { return rest_wrist_; }
  core::Vec3 grasp_wrist() const { return grasp_wrist_; }
  double grasp_width_m() const { return width_m_; }     // thumb ↔ index at contact: the object across the approach
  double grasp_depth_m() const { return depth_m_; }     // the object along the approach: what the fingers wrap
  double contact_closure() const { return contact_closure_; }
  double hold_closure() const { return hold_closure_; }  // the power grasp (= contact closure for a pinch)
  const ApertureProfile& aperture_profile() const { return aperture_; }
  core::Nanos reach_start_ns() const { return rest_ns_; }
  core::Nanos reach_end_ns() const { return rest_ns_ + reach_ns_; }
  const TrialSpec& spec() const { return spec_; }
  const core::Subject& subject() const { return subject_; }

 private:
  ReachTrial(core::Subject subject, GraspHand hand) : subject_(std::move(subject)), hand_(std::move(hand)) {}
  void plan(const SubjectStyle& style);
  // Normalised progress of the movement at t: which phase and the minimum-jerk s (0 at rest, 1 at the grasp).
  Phase phase_at(core::Nanos t_ns, double& tau, double& s) const;
  core::ArmAngles seed_at(core::Nanos t_ns) const;
  GroundTruth at_with_seed(core::Nanos t_ns, const core::ArmAngles& seed) const;

  core::Subject subject_;
  GraspHand hand_;
  TrialSpec spec_;
  core::Nanos rest_ns_ = 0, reach_ns_ = 0, hold_ns_ = 0, return_ns_ = 0, duration_ns_ = 0;
  core::ArmAngles rest_angles_;
  core::Vec3 rest_wrist_, grasp_wrist_, approach_, bow_;
  double rest_swivel_ = 0.0, grasp_swivel_ = 0.0, grasp_pronation_ = 0.0, grasp_wrist_flexion_ = 0.0;
  double width_m_ = 0.0, depth_m_ = 0.0, rest_closure_ = 0.0, rest_aperture_ = 0.0;
  double contact_closure_ = 0.0, hold_closure_ = 0.0;
  core::Nanos enclose_ns_ = 0;
  ApertureProfile aperture_;
  core::Nanos knot_ns_ = 10 * core::kNsPerMs;
  std::vector<core::ArmAngles> knots_;  // IK solutions every knot_ns_ (seeds for at())
};

// Raw exoskeleton channels for joint angles with the subject's calibration: raw = offset + deg / gain, rounded
// and clamped to 12 bits (0..4095); channels that carry no arm axis stay at their offset.
std::vector<std::uint16_t> exo_counts(const core::ExoCalibration& exo, const core::ArmAngles& angles);

// Deterministic uniform numbers in [0, 1) from a seed (splitmix64), the same on every platform.
class SimRandom {
 public:
  explicit SimRandom(std::uint64_t seed) : state_(seed) {}
  double uniform();                           // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  std::uint64_t next_u64();

 private:
  std::uint64_t state_;
};

}  // namespace graspd::drivers::sim
