// Replay, fusion side: warmed clock fits, then the take's samples through the Fuser (see clip_replay_fuse.hpp).
//
// How the prior observations reach the Fuser's fits without leaving anything else behind:
// - the glove's go through the Fuser as copies of its first sample; the frames they make are dropped and their
//   counts taken off the Fuser's statistics (the exoskeleton history is still empty then, so they touch nothing);
// - the exoskeleton's would land in the arm history, where a prior arm state next to the take's first frame would
//   change how the take's first glove frames are interpolated. So its fit is a fusion::StreamClock of this file's,
//   warmed with them, which maps each of the take's frames; the Fuser gets the frame with device time = host time =
//   that mapped time, and its own exoskeleton fit, fitted to points on the line host = device, maps each to itself.
//   The order of feeding stays the recorded arrival order. Cold (no priors), this is exactly the Fuser's own mapping.
#include "recorder/clip_replay_fuse.hpp"

#include <algorithm>

namespace graspd::recorder {
namespace {

// The samples the Fuser maps (it refuses the others before its clock sees them): timed, the subject's glove.
bool glove_mapped(const core::GloveSample& s, const core::Subject& subject) {
  return s.device_ns && s.sensors == subject.glove.sensors;
}
bool exo_mapped(const core::ExoSample& s, const core::Subject& subject) {
  return s.channels >= subject.exo.channels();
}

std::vector<ClockObservation> glove_observations(const DecodedDevices& d, const core::Subject& subject) {
  std::vector<ClockObservation> out;
  for (const core::GloveSample& s : d.glove_samples) {
    if (glove_mapped(s, subject)) out.push_back({*s.device_ns, s.host_ns});
  }
  return out;
}

std::vector<ClockObservation> exo_observations(const DecodedDevices& d, const core::Subject& subject) {
  std::vector<ClockObservation> out;
  for (const core::ExoSample& s : d.exo_samples) {
    if (exo_mapped(s, subject)) out.push_back({s.device_ns, s.host_ns});
  }
  return out;
}

// How one device's fit starts, and its prior observations (clip_replay_clock.hpp).
ClockWarmup plan_warmup(const ClipContents& clip, v1::ClipDevice device, std::span<const ClockObservation> obs,
                        const fusion::ClockOptions& options, std::vector<ClockObservation>& priors) {
  if (obs.empty()) return {0, 0, "no device times: frames are timed at their arrival, as the recorder's were"};
  const core::Nanos period_ns = median_period_ns(obs);
  const SegmentLine line(obs, options);
  const core::Nanos first_device_ns = obs.front().device_ns;
  ClockWarmup w = warmth_of(clip, device, {obs.front().host_ns, line.host_at(first_device_ns)}, period_ns);
  priors = line.priors(first_device_ns, w.prior_observations, period_ns);
  w.prior_observations = priors.size();
  w.segment_observations = line.segment_observations();
  return w;
}

fusion::FuserStats minus(fusion::FuserStats a, const fusion::FuserStats& b) {
  a.glove_samples -= b.glove_samples;
  a.exo_samples -= b.exo_samples;
  a.frames -= b.frames;
  a.stale_frames -= b.stale_frames;
  a.extrapolated_frames -= b.extrapolated_frames;
  a.rejected_glove -= b.rejected_glove;
  a.rejected_exo -= b.rejected_exo;
  return a;
}

void warm_glove(fusion::Fuser& fuser, const core::GloveSample& first, const std::vector<ClockObservation>& priors) {
  for (const ClockObservation& p : priors) {
    core::GloveSample s = first;
    s.device_ns = p.device_ns;
    s.host_ns = p.host_ns;
    fuser.add_glove(s);
  }
  std::vector<fusion::FusedFrame> dropped;
  fuser.flush(dropped);
}

// The exoskeleton's samples with their times mapped by a fit warmed with `priors`, as the Fuser takes them (above).
std::vector<core::ExoSample> premapped_exo(const DecodedDevices& d, const core::Subject& subject,
                                           const std::vector<ClockObservation>& priors,
                                           const fusion::ClockOptions& options) {
  fusion::StreamClock clock(options);
  for (const ClockObservation& p : priors) clock.map(p.device_ns, p.host_ns);
  std::vector<core::ExoSample> out = d.exo_samples;
  for (core::ExoSample& s : out) {
    if (!exo_mapped(s, subject)) continue;
    s.device_ns = clock.map(s.device_ns, s.host_ns);
    s.host_ns = s.device_ns;
  }
  return out;
}

// Both streams in arrival order (exoskeleton first on a tie), polled at each arrival, as the recorder fused them.
std::vector<fusion::FusedFrame> fuse(fusion::Fuser& fuser, const std::vector<core::GloveSample>& glove,
                                     const std::vector<core::ExoSample>& exo, const std::vector<core::ExoSample>& mapped) {
  std::vector<fusion::FusedFrame> frames;
  std::size_t gi = 0, ei = 0;
  while (gi < glove.size() || ei < exo.size()) {
    const bool glove_next = ei >= exo.size() || (gi < glove.size() && glove[gi].host_ns < exo[ei].host_ns);
    const core::Nanos now = glove_next ? glove[gi].host_ns : exo[ei].host_ns;
    if (glove_next) fuser.add_glove(glove[gi++]);
    else fuser.add_exo(mapped[ei++]);
    fuser.poll(now, frames);
  }
  fuser.flush(frames);
  return frames;
}

}  // namespace

core::Result<FusedTake> fuse_take(const ClipContents& clip, const DecodedDevices& decoded, const core::Subject& subject,
                                  const fusion::FuserOptions& options, bool warm_clocks) {
  auto fuser = fusion::Fuser::create(subject, options);
  if (!fuser) return core::make_error("header calibration: " + fuser.error().message);
  FusedTake out;
  std::vector<ClockObservation> glove_priors, exo_priors;
  if (warm_clocks) {
    out.clocks.glove = plan_warmup(clip, v1::CLIP_DEVICE_CYBERGLOVE, glove_observations(decoded, subject),
                                   options.glove_clock, glove_priors);
    out.clocks.exo =
        plan_warmup(clip, v1::CLIP_DEVICE_GYPSY, exo_observations(decoded, subject), options.exo_clock, exo_priors);
  } else {
    out.clocks.glove.why = out.clocks.exo.why = "cold: asked to start at the take's first sample";
  }
  if (!glove_priors.empty()) {
    const auto first = std::find_if(decoded.glove_samples.begin(), decoded.glove_samples.end(),
                                    [&](const core::GloveSample& s) { return glove_mapped(s, subject); });
    warm_glove(*fuser, *first, glove_priors);
  }
  const fusion::FuserStats warm = fuser->stats();
  out.frames = fuse(*fuser, decoded.glove_samples, decoded.exo_samples,
                    premapped_exo(decoded, subject, exo_priors, options.exo_clock));
  out.stats = minus(fuser->stats(), warm);
  return out;
}

}  // namespace graspd::recorder
