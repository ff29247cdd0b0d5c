// The reach-and-grasp trial: planning (targets, durations, profiles, IK knots) and ground truth at a time.
#include "drivers/sim/reach.hpp"

#include <algorithm>
#include <cmath>

#include "drivers/sim/arm_ik.hpp"

namespace graspd::drivers::sim {
namespace {

using core::ArmAxis;
using core::Nanos;
using core::Vec3;

Nanos seconds_to_ns(double s) { return static_cast<Nanos>(std::llround(s * 1e9)); }

// Standing relaxed: arm slightly forward and out, elbow bent, forearm pointing forward-down.
core::ArmAngles rest_pose() {
  core::ArmAngles q;
  q[ArmAxis::shoulder_flexion] = core::deg_to_rad(5.0);
  q[ArmAxis::shoulder_abduction] = core::deg_to_rad(6.0);
  q[ArmAxis::shoulder_rotation] = core::deg_to_rad(5.0);
  q[ArmAxis::elbow_flexion] = core::deg_to_rad(25.0);
  return q;
}

core::ArmAngles lerp_angles(const core::ArmAngles& a, const core::ArmAngles& b, double f) {
  core::ArmAngles r;
  for (std::size_t i = 0; i < core::kArmAxes; ++i) r.rad[i] = a.rad[i] + (b.rad[i] - a.rad[i]) * f;
  return r;
}

}  // namespace

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::rest: return "rest";
    case Phase::reach: return "reach";
    case Phase::hold: return "hold";
    case Phase::ret: return "return";
    case Phase::rest_after: return "rest_after";
  }
  return "?";
}

std::uint64_t SimRandom::next_u64() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double SimRandom::uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

core::Result<ReachTrial> ReachTrial::create(const core::Subject& subject, const SubjectStyle& style,
                                            const TrialSpec& spec) {
  if (spec.angle_deg < 0 || spec.angle_deg > 90) {
    return core::make_error("sim: trial angle " + std::to_string(spec.angle_deg) + " outside 0..90 degrees");
  }
  auto hand = GraspHand::create(subject);
  if (!hand) return core::make_error("sim: subject " + subject.id + ": " + hand.error().message);
  ReachTrial trial(subject, std::move(*hand));
  trial.spec_ = spec;
  trial.plan(style);
  const double reach_m = subject.arm.upper_arm_m + subject.arm.forearm_m;
  if (core::distance(trial.grasp_wrist_, subject.arm.shoulder_m) > 0.97 * reach_m) {
    return core::make_error("sim: subject " + subject.id + ": the grasp pose for the object at angle " +
                            std::to_string(spec.angle_deg) + " is out of the arm's reach");
  }
  // IK knots along the whole trial, each seeded with the previous one (one continuous branch).
  core::ArmAngles q = trial.rest_angles_;
  for (Nanos t = 0; t <= trial.duration_ns_ + trial.knot_ns_; t += trial.knot_ns_) {
    const Nanos tc = std::min(t, trial.duration_ns_);
    core::ArmAngles seed = q;
    const GroundTruth g = trial.at_with_seed(tc, seed);
    q = g.arm;
    trial.knots_.push_back(q);
  }
  return trial;
}

void ReachTrial::plan(const SubjectStyle& style) {
  SimRandom rng(spec_.seed * 0x2545F4914F6CDD1DULL + static_cast<std::uint64_t>(spec_.angle_deg) * 1009 +
                static_cast<std::uint64_t>(spec_.attempt));
  const double speed = rng.uniform(0.93, 1.07);
  rest_ns_ = seconds_to_ns(style.rest_s * rng.uniform(0.9, 1.1));
  reach_ns_ = seconds_to_ns(style.reach_s * speed);
  hold_ns_ = seconds_to_ns(style.hold_s * rng.uniform(0.9, 1.1));
  return_ns_ = seconds_to_ns(style.return_s * speed);
  duration_ns_ = 2 * rest_ns_ + reach_ns_ + hold_ns_ + return_ns_;

  const bool right = subject_.hand == core::Hand::right;
  const double th = core::deg_to_rad(spec_.angle_deg);
  approach_ = Vec3{right ? -std::sin(th) : std::sin(th), -std::cos(th), 0.0};
  const Vec3 across{-approach_.y, approach_.x, 0.0};
  const Vec3& size = spec_.object.size_m;
  const double depth = std::fabs(approach_.x) * size.x + std::fabs(approach_.y) * size.y;
  depth_m_ = depth;
  width_m_ = std::fabs(across.x) * size.x + std::fabs(across.y) * size.y;
  const Vec3 jitter{rng.uniform(-0.004, 0.004), rng.uniform(-0.004, 0.004), rng.uniform(-0.004, 0.004)};
  grasp_wrist_ = spec_.object.center_m - approach_ * (0.5 * depth + 0.45 * subject_.arm.hand_m) + jitter;

  rest_angles_ = rest_pose();
  const core::ArmPose rest = core::arm_forward_kinematics(subject_.arm, subject_.hand, rest_angles_);
  rest_wrist_ = rest.wrist;
  rest_swivel_ = swivel_angle(rest, subject_.hand);
  grasp_swivel_ = core::deg_to_rad(style.swivel_deg + 0.2 * spec_.angle_deg + rng.uniform(-4.0, 4.0));
  grasp_pronation_ = core::deg_to_rad(style.pronation_deg - 0.3 * spec_.angle_deg);
  grasp_wrist_flexion_ = core::deg_to_rad(style.wrist_flexion_deg);
  bow_ = approach_ * (-style.approach_m) + Vec3{0, 0, style.lift_m};

  rest_closure_ = style.rest_closure;
  rest_aperture_ = hand_.aperture_at(rest_closure_);
  aperture_.rest_m = rest_aperture_;
  aperture_.grasp_m = std::clamp(width_m_, hand_.min_aperture_m(), hand_.max_aperture_m());
  aperture_.peak_m = std::min(hand_.max_aperture_m(), width_m_ + style.peak_margin_m * rng.uniform(0.85, 1.15));
  aperture_.peak_m = std::max(aperture_.peak_m, std::max(aperture_.grasp_m, aperture_.rest_m));
  aperture_.peak_fraction = std::clamp(style.peak_fraction + rng.uniform(-0.03, 0.03), 0.55, 0.75);
  contact_closure_ = hand_.closure_for_aperture(aperture_.grasp_m);
  enclose_ns_ = std::min(seconds_to_ns(std::max(style.enclose_s, 0.0)), hold_ns_ / 2);
  hold_closure_ = enclose_ns_ > 0 ? hand_.power_closure(depth_m_, contact_closure_) : contact_closure_;
}

Phase ReachTrial::phase_at(Nanos t_ns, double& tau, double& s) const {
  const Nanos t = std::clamp<Nanos>(t_ns, 0, duration_ns_);
  const Nanos reach_end = rest_ns_ + reach_ns_, hold_end = reach_end + hold_ns_;
  const Nanos ret_end = hold_end + return_ns_;
  if (t < rest_ns_) return tau = 0.0, s = 0.0, Phase::rest;
  if (t < reach_end) {
    tau = static_cast<double>(t - rest_ns_) / static_cast<double>(reach_ns_);
    return s = min_jerk(tau), Phase::reach;
  }
  if (t < hold_end) return tau = 1.0, s = 1.0, Phase::hold;
  if (t < ret_end) {
    tau = static_cast<double>(t - hold_end) / static_cast<double>(return_ns_);
    return s = 1.0 - min_jerk(tau), Phase::ret;
  }
  return tau = 1.0, s = 0.0, Phase::rest_after;
}

Vec3 ReachTrial::planned_wrist(Nanos t_ns) const {
  double tau = 0.0, s = 0.0;
  phase_at(t_ns, tau, s);
  return rest_wrist_ + (grasp_wrist_ - rest_wrist_) * s + bow_ * (4.0 * s * (1.0 - s));
}

double ReachTrial::planned_swivel(Nanos t_ns) const {
  double tau = 0.0, s = 0.0;
  phase_at(t_ns, tau, s);
  return rest_swivel_ + (grasp_swivel_ - rest_swivel_) * s;
}

core::ArmAngles ReachTrial::seed_at(Nanos t_ns) const {
  if (knots_.empty()) return rest_angles_;
  const Nanos t = std::clamp<Nanos>(t_ns, 0, duration_ns_);
  const auto k = static_cast<std::size_t>(t / knot_ns_);
  if (k + 1 >= knots_.size()) return knots_.back();
  const double f = static_cast<double>(t - static_cast<Nanos>(k) * knot_ns_) / static_cast<double>(knot_ns_);
  return lerp_angles(knots_[k], knots_[k + 1], f);
}

GroundTruth ReachTrial::at(Nanos t_ns) const { return at_with_seed(t_ns, seed_at(t_ns)); }

GroundTruth ReachTrial::at_with_seed(Nanos t_ns, const core::ArmAngles& seed) const {
  GroundTruth g;
  g.t_ns = std::clamp<Nanos>(t_ns, 0, duration_ns_);
  double tau = 0.0, s = 0.0;
  g.phase = phase_at(g.t_ns, tau, s);
  g.planned_wrist_m = planned_wrist(g.t_ns);
  g.swivel_rad = planned_swivel(g.t_ns);
  core::ArmAngles q = seed;
  q[ArmAxis::forearm_pronation] = grasp_pronation_ * s;
  q[ArmAxis::wrist_flexion] = grasp_wrist_flexion_ * s;
  q[ArmAxis::wrist_deviation] = 0.0;
  g.arm = solve_arm_ik(subject_.arm, subject_.hand, g.planned_wrist_m, g.swivel_rad, q).angles;
  g.pose = core::arm_forward_kinematics(subject_.arm, subject_.hand, g.arm);

  const Nanos hold_t = g.t_ns - (rest_ns_ + reach_ns_);
  switch (g.phase) {
    case Phase::rest: case Phase::rest_after: g.closure = rest_closure_; break;
    case Phase::reach: g.closure = hand_.closure_for_aperture(aperture_.at(tau)); break;
    case Phase::hold:
      g.enclose = enclose_ns_ > 0 ? min_jerk(static_cast<double>(hold_t) / static_cast<double>(enclose_ns_)) : 1.0;
      g.closure = contact_closure_ + (hold_closure_ - contact_closure_) * g.enclose;
      break;
    case Phase::ret:
      g.enclose = 1.0 - min_jerk(tau);
      g.closure = hold_closure_ + (rest_closure_ - hold_closure_) * min_jerk(tau);
      break;
  }
  g.aperture_m = g.phase == Phase::reach ? aperture_.at(tau) : hand_.aperture_at(g.closure);
  g.glove_raw = hand_.raw_at(g.closure);
  g.hand_rad = hand_.handshape_at(g.closure);
  g.keypoints = core::hand_keypoints(g.hand_rad, subject_.arm.hand_m, g.pose.forearm);
  g.cf = hand_.model().convergence_factor(g.hand_rad);
  return g;
}

std::vector<std::uint16_t> exo_counts(const core::ExoCalibration& exo, const core::ArmAngles& angles) {
  std::vector<std::uint16_t> out(exo.channels());
  for (std::size_t c = 0; c < out.size(); ++c) {
    out[c] = static_cast<std::uint16_t>(std::clamp(std::lround(exo.offset[c]), 0L, 4095L));
  }
  for (std::size_t a = 0; a < core::kArmAxes; ++a) {
    const std::size_t c = exo.channel[a];
    const double raw = exo.offset[c] + core::rad_to_deg(angles.rad[a]) / exo.gain_deg[c];
    out[c] = static_cast<std::uint16_t>(std::clamp(std::lround(raw), 0L, 4095L));
  }
  return out;
}

}  // namespace graspd::drivers::sim
