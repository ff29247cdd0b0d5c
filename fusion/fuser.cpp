// Fusion of glove and exoskeleton samples into FusedFrames (see fuser.hpp).
#include "fusion/fuser.hpp"

#include <algorithm>

namespace graspd::fusion {

using core::Nanos;

core::ArmAngles ArmAnglesLerp::operator()(const core::ArmAngles& a, const core::ArmAngles& b, double f) const {
  core::ArmAngles r;
  for (std::size_t i = 0; i < core::kArmAxes; ++i) r.rad[i] = a.rad[i] + (b.rad[i] - a.rad[i]) * f;
  return r;
}

core::Result<Fuser> Fuser::create(const core::Subject& subject, FuserOptions options) {
  auto hand = core::HandModel::create(subject, options.hand);
  if (!hand) return hand.error();
  return Fuser(subject, options, std::move(hand.value()));
}

Fuser::Fuser(const core::Subject& subject, FuserOptions options, core::HandModel hand)
    : subject_(subject),
      options_(options),
      hand_(std::move(hand)),
      glove_clock_(options.glove_clock),
      exo_clock_(options.exo_clock),
      exo_(options.exo_history) {}

void Fuser::add_exo(const core::ExoSample& sample) {
  ++stats_.exo_samples;
  if (sample.channels < subject_.exo.channels()) {
    ++stats_.rejected_exo;
    return;
  }
  const Nanos t = exo_clock_.map(sample.device_ns, sample.host_ns);
  if (!exo_.push(t, core::arm_angles(subject_.exo, sample.values()))) ++stats_.rejected_exo;
}

void Fuser::add_glove(const core::GloveSample& sample) {
  ++stats_.glove_samples;
  if (sample.sensors != subject_.glove.sensors) {
    ++stats_.rejected_glove;
    return;
  }
  const Nanos t = glove_clock_.map(sample.device_ns, sample.host_ns);
  pending_.push_back({t, sample.host_ns, hand_.handshape(sample.values())});
}

void Fuser::emit(const Pending& p, std::vector<FusedFrame>& out) {
  out.push_back(fuse(p.t_ns, p.hand));
  FusedFrame& f = out.back();
  f.arrival_ns = p.arrival_ns;
  ++stats_.frames;
  if (f.stale) ++stats_.stale_frames;
  if (f.extrapolated) ++stats_.extrapolated_frames;
}

std::size_t Fuser::poll(Nanos now_ns, std::vector<FusedFrame>& out) {
  std::size_t n = 0;
  const std::optional<Nanos> newest = exo_.newest_ns();
  while (!pending_.empty()) {
    const Pending& p = pending_.front();
    const bool arm_caught_up = newest && *newest >= p.t_ns;
    const bool waited = now_ns - p.arrival_ns >= options_.max_delay_ns;
    if (!arm_caught_up && !waited && pending_.size() <= options_.max_pending) break;
    emit(p, out);
    pending_.pop_front();
    ++n;
  }
  return n;
}

std::size_t Fuser::flush(std::vector<FusedFrame>& out) {
  const std::size_t n = pending_.size();
  for (const Pending& p : pending_) emit(p, out);
  pending_.clear();
  return n;
}

FusedFrame Fuser::fuse(Nanos t_ns, const core::Handshape& hand) const {
  FusedFrame f;
  f.t_ns = t_ns;
  f.arrival_ns = t_ns;
  f.hand_rad = hand;
  const StateAt<core::ArmAngles> arm = exo_.at(t_ns);
  f.cf = hand_.convergence_factor(hand);
  if (!arm.value) {
    f.stale = true;
    return f;
  }
  f.extrapolated = arm.reach == Reach::extrapolated;
  f.arm = *arm.value;
  const core::ArmPose pose = core::arm_forward_kinematics(subject_.arm, subject_.hand, f.arm);
  f.shoulder = pose.shoulder;
  f.elbow = pose.elbow;
  f.wrist = pose.wrist;
  core::Handshape attached = hand;
  const core::WristFrame* frame = &pose.forearm;
  if (options_.wrist == WristSource::exo) {
    attached[static_cast<std::size_t>(core::HandSensor::wrist_pitch)] = 0.0;
    attached[static_cast<std::size_t>(core::HandSensor::wrist_yaw)] = 0.0;
    frame = &pose.hand;
  }
  const core::HandKeypoints k = core::hand_keypoints(attached, subject_.arm.hand_m, *frame);
  f.fingertips = k.fingertips;
  f.palm = k.palm;
  return f;
}

void Fuser::fuse_recorded(std::span<const core::GloveSample> glove, std::span<const core::ExoSample> exo,
                          std::vector<FusedFrame>& out) {
  std::size_t gi = 0, ei = 0;
  while (gi < glove.size() || ei < exo.size()) {
    const bool glove_next = ei >= exo.size() || (gi < glove.size() && glove[gi].host_ns < exo[ei].host_ns);
    const core::Nanos now = glove_next ? glove[gi].host_ns : exo[ei].host_ns;
    if (glove_next) add_glove(glove[gi++]);
    else add_exo(exo[ei++]);
    poll(now, out);
  }
  flush(out);
}

}  // namespace graspd::fusion
