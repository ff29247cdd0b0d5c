// The session plan: trial ids, the trial order (shuffled from a recorded seed), validation, clip headers and
// frames, and the plan's round trip through session.json.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/version.hpp"
#include "recorder/session.hpp"
#include "recorder/session_internal.hpp"

namespace graspd::recorder {
namespace {

// splitmix64: a fixed generator, so a seed gives the same order on every standard library.
std::uint64_t next_random(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

std::vector<double> vec3(const core::Vec3& v) { return {v.x, v.y, v.z}; }


core::Result<core::Vec3> vec3_from(const std::vector<double>& v, const char* key) {
  if (v.size() != 3) return core::make_error(fmt::format("session manifest: plan.{}: expected 3 values", key));
  return core::Vec3{v[0], v[1], v[2]};
}

}  // namespace

std::string make_trial_id(const std::string& subject_id, int angle_deg, std::uint32_t attempt) {
  return fmt::format("{}-a{:02d}-t{:02d}", subject_id, angle_deg, attempt);
}

std::vector<PlannedTrial> plan_trials(const SessionPlan& plan) {
  std::vector<PlannedTrial> trials;
  for (int angle : plan.angles_deg) {
    for (std::uint32_t a = 1; a <= plan.attempts; ++a) {
      trials.push_back({make_trial_id(plan.subject.id, angle, a), angle, a});
    }
  }
  if (plan.shuffle) {
    std::uint64_t state = plan.seed;
    for (std::size_t i = trials.size(); i > 1; --i) {
      std::swap(trials[i - 1], trials[next_random(state) % i]);
    }
  }
  return trials;
}

core::Status validate_plan(const SessionPlan& plan) {
  if (plan.subject.id.empty()) return core::make_error("session plan: subject.id is empty");
  if (plan.object.name.empty()) return core::make_error("session plan: object name is empty");
  if (plan.angles_deg.empty()) return core::make_error("session plan: angles: no angle");
  std::set<int> seen;
  for (int a : plan.angles_deg) {
    if (a < -360 || a > 360) return core::make_error(fmt::format("session plan: angles: {} is out of range", a));
    if (!seen.insert(a).second) return core::make_error(fmt::format("session plan: angles: {} twice", a));
  }
  if (plan.attempts == 0 || plan.attempts > 999) {
    return core::make_error(fmt::format("session plan: attempts: {} (1..999)", plan.attempts));
  }
  const core::Vec3& s = plan.object.size_m;
  if (!(s.x > 0 && s.y > 0 && s.z > 0)) return core::make_error("session plan: object size: every edge must be > 0");
  if (!(std::isfinite(plan.object.margin_m) && plan.object.margin_m >= 0)) {
    return core::make_error(fmt::format("session plan: object margin: {} m (finite, >= 0)", plan.object.margin_m));
  }
  const MotionTriggerOptions& t = plan.trigger;
  if (!(t.onset_speed_mps > t.offset_speed_mps && t.offset_speed_mps >= 0)) {
    return core::make_error(fmt::format("session plan: trigger: onset speed {} m/s must exceed offset speed {} m/s",
                                        t.onset_speed_mps, t.offset_speed_mps));
  }
  return core::validate_subject(plan.subject);
}

void fill_clip_calibration(const core::Subject& s, v1::ClipCalibration& c) {
  for (double v : vec3(s.arm.shoulder_m)) c.add_shoulder_m(v);
  c.set_upper_arm_m(s.arm.upper_arm_m);
  c.set_forearm_m(s.arm.forearm_m);
  c.set_hand_m(s.arm.hand_m);
  c.set_hand(std::string(core::to_string(s.hand)));
  for (std::size_t ch : s.exo.channel) c.add_exo_channel_map(static_cast<int>(ch));
  for (double v : s.exo.offset) c.add_exo_offset(v);
  for (double v : s.exo.gain_deg) c.add_exo_gain_deg(v);
  c.set_glove_sensors(static_cast<int>(s.glove.sensors));
  for (double v : s.glove.offset) c.add_glove_offset(v);
  for (double v : s.glove.gain_rad) c.add_glove_gain_rad(v);
  for (double v : s.glove.flat_raw) c.add_glove_flat_raw(v);
  for (double v : s.glove.fist_raw) c.add_glove_fist_raw(v);
}

namespace session_detail {

v1::ClipHeader make_clip_header(const SessionPlan& plan, const std::string& session_id, const PlannedTrial& trial,
                                const std::string& clip_name, const SessionRecorderOptions& options,
                                core::Nanos start_ns) {
  v1::ClipHeader h;
  h.set_format_version(1);
  h.set_subject_id(plan.subject.id);
  h.set_subject_toml(plan.subject_toml.empty() ? core::format_subject(plan.subject) : plan.subject_toml);
  fill_clip_calibration(plan.subject, *h.mutable_calibration());
  h.set_object_name(plan.object.name);
  for (double v : vec3(plan.object.center_m)) h.add_object_center_m(v);
  for (double v : vec3(plan.object.size_m)) h.add_object_size_m(v);
  h.set_object_margin_m(plan.object.margin_m);
  h.set_angle_deg(trial.angle_deg);
  h.set_attempt(trial.attempt);
  for (const auto& d : options.devices) *h.add_devices() = d;
  if (options.fuse_delay_ns) h.set_fuse_delay_ns(*options.fuse_delay_ns);
  h.set_software_version(options.software_version.empty() ? core::kVersion : options.software_version);
  h.set_start_host_ns(start_ns);
  h.set_session_id(session_id);
  h.set_trial_id(trial.trial_id);
  h.set_clip_name(clip_name);
  return h;
}

ManifestPlan to_manifest_plan(const SessionPlan& plan) {
  ManifestPlan p;
  p.subject_toml = plan.subject_toml.empty() ? core::format_subject(plan.subject) : plan.subject_toml;
  p.object_center_m = vec3(plan.object.center_m);
  p.object_size_m = vec3(plan.object.size_m);
  p.angles_deg = plan.angles_deg;
  p.attempts = plan.attempts;
  p.shuffle = plan.shuffle;
  p.seed = plan.seed;
  p.auto_trigger = plan.auto_trigger;
  p.onset_speed_mps = plan.trigger.onset_speed_mps;
  p.offset_speed_mps = plan.trigger.offset_speed_mps;
  return p;
}

core::Result<SessionPlan> plan_from_manifest(const SessionManifest& m) {
  if (!m.plan) return core::make_error("session manifest: no key \"plan\" (not a guided session)");
  const ManifestPlan& p = *m.plan;
  auto subject = core::parse_subject(p.subject_toml, "session manifest: plan.subject_toml");
  if (!subject) return subject.error();
  auto center = vec3_from(p.object_center_m, "object_center_m");
  if (!center) return center.error();
  auto size = vec3_from(p.object_size_m, "object_size_m");
  if (!size) return size.error();
  SessionPlan plan;
  plan.session_id = m.session_id;
  plan.subject = std::move(*subject);
  plan.subject_toml = p.subject_toml;
  plan.object = {m.object_name, *center, *size, m.object_margin_m};
  plan.angles_deg = p.angles_deg;
  plan.attempts = p.attempts;
  plan.shuffle = p.shuffle;
  plan.seed = p.seed;
  plan.auto_trigger = p.auto_trigger;
  if (p.onset_speed_mps > 0) plan.trigger.onset_speed_mps = p.onset_speed_mps;
  if (p.offset_speed_mps > 0) plan.trigger.offset_speed_mps = p.offset_speed_mps;
  return plan;
}

std::string device_name(v1::ClipDevice device) {
  switch (device) {
    case v1::CLIP_DEVICE_CYBERGLOVE: return "cyberglove";
    case v1::CLIP_DEVICE_GYPSY: return "gypsy";
    default: return "device";
  }
}

}  // namespace session_detail
}  // namespace graspd::recorder
