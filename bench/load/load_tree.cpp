// The simulated subject's tree tags (see load_tree.hpp).
#include "load_tree.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "drivers/sim/offline.hpp"
#include "drivers/sim/rig.hpp"
#include "drivers/sim/session.hpp"
#include "fusion/fuser.hpp"
#include "matcher/tagger.hpp"

namespace graspd::bench {

namespace {

namespace sim = drivers::sim;
using core::Nanos;

constexpr int kAttempts = 10;                          // per angle and simulated session: 40 trials
constexpr std::uint64_t kTreeSeed = 0x10AD'7EE0'0000;  // + session index; the live trials use seed 1
constexpr Nanos kSessionT0 = 1000 * core::kNsPerSec;   // host time of a session's start (any positive time)

// A session's fused frames as graspd's pipeline makes them (FuserOptions defaults: fused at once on the glove's
// sample, the arm interpolated or extrapolated from the exoskeleton history), samples in arrival order.
std::vector<fusion::FusedFrame> fuse(const core::Subject& subject, const sim::DecodedSamples& d) {
  auto fuser = fusion::Fuser::create(subject, fusion::FuserOptions{});
  if (!fuser) throw std::runtime_error("tree: fusion for subject " + subject.id + ": " + fuser.error().message);
  std::vector<fusion::FusedFrame> frames;
  frames.reserve(d.glove.size());
  fuser->fuse_recorded(d.glove, d.exo, frames);
  return frames;
}

// A fused frame as the recorder stores it and `graspctl tree build` reads it back (nullopt: stale, no arm).
std::optional<matcher::ClipFrame> clip_frame(const fusion::FusedFrame& f, std::size_t sensors) {
  if (f.stale) return std::nullopt;
  matcher::ClipFrame c;
  c.arm = {f.shoulder, f.elbow, f.wrist};
  c.cf = f.cf;
  c.hand.angles_rad.assign(f.hand_rad.begin(), f.hand_rad.begin() + static_cast<std::ptrdiff_t>(sensors));
  std::array<core::Vec3, matcher::kKeypoints> k;
  std::copy(f.fingertips.begin(), f.fingertips.end(), k.begin());
  std::copy(f.palm.begin(), f.palm.end(), k.begin() + core::kFingers);
  c.hand.keypoints_m = k;
  return c;
}

// The protocol's trials of session `index`, none with a live trial's seed, after a warm-up trial that is not
// tagged (it lets the fuser's clock fits settle, as `graspctl sim dataset` does).
std::vector<sim::TrialSpec> session_trials(const SimTreeInput& in, std::size_t index) {
  std::vector<sim::TrialSpec> specs;
  for (const sim::TrialSpec& s : sim::protocol_trials(in.object, kAttempts, kTreeSeed + index)) {
    if (std::find(in.live_seeds.begin(), in.live_seeds.end(), s.seed) == in.live_seeds.end()) specs.push_back(s);
  }
  if (specs.empty()) throw std::runtime_error(fmt::format("tree: session {}: every trial is a live one", index));
  specs.insert(specs.begin(), specs.front());
  return specs;
}

void add_session(const SimTreeInput& in, std::size_t index, SimTreeTags& out) {
  const std::vector<sim::TrialSpec> specs = session_trials(in, index);
  auto seq = sim::TrialSequence::create(in.subject, sim::SubjectStyle{}, specs, false);
  if (!seq) throw std::runtime_error(fmt::format("tree: subject {}: session {}: {}", in.subject.id, index,
                                                 seq.error().message));
  sim::RigOptions options;  // the rig's drifting clocks (glove −200 ppm, exoskeleton +200 ppm) and ±2 ms jitter
  options.seed = kTreeSeed + index;
  const auto period = static_cast<Nanos>(1e9 / in.glove_rate_hz);
  const sim::OfflineStreams streams =
      sim::make_offline_streams(*seq, options, kSessionT0, seq->pass_duration_ns(), period);
  const sim::DecodedSamples decoded = sim::decode_offline(streams);
  out.rejected_bytes += decoded.glove_bad + decoded.exo_bad;
  const std::vector<fusion::FusedFrame> frames = fuse(in.subject, decoded);
  std::size_t next = 0;
  for (std::size_t t = 1; t < specs.size() && out.tags.size() < in.tags; ++t) {
    const Nanos start = kSessionT0 + seq->trial_start_ns(t), end = kSessionT0 + seq->trial_start_ns(t + 1);
    std::vector<std::optional<matcher::ClipFrame>> clip;
    while (next < frames.size() && frames[next].t_ns < start) ++next;
    for (; next < frames.size() && frames[next].t_ns < end; ++next) {
      clip.push_back(clip_frame(frames[next], in.subject.glove.sensors));
      if (!clip.back()) ++out.stale_frames;
    }
    const std::string id = fmt::format("{}-tree-s{:03}-a{:02}-t{:02}", in.subject.id, index, specs[t].angle_deg,
                                       specs[t].attempt + 1);
    const std::vector<matcher::Tag> tags = matcher::tag_frames(id, clip, in.interval);
    out.tags.insert(out.tags.end(), tags.begin(), tags.end());
    ++out.clips;
  }
  ++out.sessions;
}

}  // namespace

SimTreeTags sim_tree_tags(const SimTreeInput& input) {
  SimTreeTags out;
  out.tags.reserve(input.tags + 64);
  for (std::size_t s = 0; out.tags.size() < input.tags; ++s) {
    const std::size_t before = out.tags.size();
    add_session(input, s, out);
    if (out.tags.size() == before) {
      throw std::runtime_error(fmt::format("tree: subject {}: session {} gave no tags", input.subject.id, s));
    }
  }
  out.tags.resize(input.tags);
  return out;
}

}  // namespace graspd::bench
