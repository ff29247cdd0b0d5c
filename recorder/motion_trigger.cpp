// Motion onset / offset from wrist speed, and the pre-roll ring.
#include "recorder/motion_trigger.hpp"

#include <cmath>

namespace graspd::recorder {

MotionTrigger::MotionTrigger(MotionTriggerOptions options) : options_(options) {}

void MotionTrigger::reset() {
  armed_ = false;
  track_.clear();
  speed_.reset();
  moving_ = false;
  run_start_ns_.reset();
}

MotionEdge MotionTrigger::update(core::Nanos t_ns, const core::Vec3& wrist_m) {
  if (!track_.empty() && (t_ns <= track_.back().t_ns || t_ns - track_.back().t_ns > options_.max_frame_gap_ns)) {
    if (t_ns <= track_.back().t_ns) return MotionEdge::none;  // out of order: ignore the frame
    track_.clear();                                           // a gap: speeds restart after it
  }
  track_.push_back({t_ns, wrist_m});
  // Keep the newest point at least speed_window_ns older than t_ns (the reference), drop anything before it.
  while (track_.size() > 2 && t_ns - track_[1].t_ns >= options_.speed_window_ns) track_.pop_front();
  if (track_.size() < 2) return MotionEdge::none;
  const Point& ref = track_.front();
  if (t_ns - ref.t_ns < options_.speed_window_ns && options_.speed_window_ns > 0) return MotionEdge::none;
  const core::Vec3 d = wrist_m - ref.wrist_m;
  const double dt_s = static_cast<double>(t_ns - ref.t_ns) / static_cast<double>(core::kNsPerSec);
  const double speed = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z) / dt_s;
  speed_ = speed;

  if (!armed_) return arm(t_ns, speed);
  const bool towards_other = moving_ ? speed < options_.offset_speed_mps : speed > options_.onset_speed_mps;
  if (!towards_other) {
    run_start_ns_.reset();
    return MotionEdge::none;
  }
  if (!run_start_ns_) run_start_ns_ = t_ns;
  const core::Nanos hold = moving_ ? options_.offset_hold_ns : options_.onset_hold_ns;
  if (t_ns - *run_start_ns_ < hold) return MotionEdge::none;
  moving_ = !moving_;
  edge_ns_ = *run_start_ns_;
  run_start_ns_.reset();
  return moving_ ? MotionEdge::onset : MotionEdge::offset;
}

// Not armed yet: an onset needs the wrist to have been still (below the offset speed for the offset hold) first,
// so a session that begins mid-motion does not start a trial half way through a reach.
MotionEdge MotionTrigger::arm(core::Nanos t_ns, double speed_mps) {
  if (speed_mps >= options_.offset_speed_mps) {
    run_start_ns_.reset();
    return MotionEdge::none;
  }
  if (!run_start_ns_) run_start_ns_ = t_ns;
  if (t_ns - *run_start_ns_ >= options_.offset_hold_ns) {
    armed_ = true;
    run_start_ns_.reset();
  }
  return MotionEdge::none;
}

void PreRollBuffer::push_raw(const v1::RawChunk& raw, core::Nanos now_ns) {
  entries_.push_back({raw.host_ns(), raw});
  prune(now_ns);
}

void PreRollBuffer::push_frame(const v1::ClipFrame& frame, core::Nanos now_ns) {
  entries_.push_back({frame.t_ns(), frame});
  prune(now_ns);
}

void PreRollBuffer::prune(core::Nanos now_ns) {
  while (!entries_.empty() && now_ns - entries_.front().t_ns > span_ns_) entries_.pop_front();
}

std::vector<PreRollBuffer::Entry> PreRollBuffer::take(core::Nanos since_ns) {
  std::vector<Entry> out;
  for (auto& e : entries_) {
    if (e.t_ns >= since_ns) out.push_back(std::move(e));
  }
  entries_.clear();
  return out;
}

}  // namespace graspd::recorder
