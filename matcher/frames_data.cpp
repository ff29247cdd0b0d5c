// Imported frames as tags and evaluation clips.
#include "matcher/frames_data.hpp"

#include "matcher/context.hpp"

namespace graspd::matcher {

namespace {

ArmPositions positions_of(const FrameRecord& f) {
  if (f.positions) return *f.positions;
  ArmPositions p;
  p.wrist_m = f.effector_m;  // components only: the effector stands for the wrist (zones, context)
  return p;
}

}  // namespace

std::vector<Tag> tags_from_frames(std::span<const FrameSequence> seqs, std::uint32_t interval) {
  std::vector<Tag> tags;
  const std::size_t step = interval ? interval : 1;
  for (const FrameSequence& s : seqs) {
    for (std::size_t i = 0; i + 1 < s.frames.size(); i += step) {
      const FrameRecord& f = s.frames[i];
      const FrameRecord& next = s.frames[i + 1];
      Tag t;
      t.clip = s.id;
      t.frame = static_cast<std::int64_t>(i);
      t.arm = f.positions && next.positions ? arm_components(*f.positions, *next.positions)
                                            : f.components.value_or(ArmComponents{});
      if (!(f.positions && next.positions) && !f.components) continue;  // neither: nothing to match on
      t.cf = f.cf;
      t.hand = {f.hand_rad, f.keypoints_m};
      t.context = context_between(f.effector_m, next.effector_m, next.t_ns - f.t_ns, s.object);
      tags.push_back(std::move(t));
    }
  }
  return tags;
}

core::Result<FramesEvalData> eval_data_from_frames(std::span<const FrameSequence> seqs) {
  FramesEvalData d;
  std::size_t angles = 0;
  for (const FrameSequence& s : seqs) {
    if (s.frames.size() < 2) {
      return core::make_error("sequence " + s.id + ": " + std::to_string(s.frames.size()) +
                              " frame(s); evaluation needs at least two");
    }
    EvalClip c;
    c.id = s.id;
    c.subject = s.subject;
    c.object = s.object;
    c.object_name = s.object_name;
    for (const FrameRecord& f : s.frames) {
      if (angles == 0) angles = f.hand_rad.size();
      if (f.hand_rad.size() != angles) {
        return core::make_error("sequence " + s.id + ": " + std::to_string(f.hand_rad.size()) +
                                " hand angles, earlier frames have " + std::to_string(angles));
      }
      EvalFrame e;
      e.t_ns = f.t_ns;
      e.arm = positions_of(f);
      e.arm.wrist_m = f.effector_m;
      if (!f.positions) e.components = f.components;
      e.has_keypoints = f.keypoints_m.has_value();
      if (f.keypoints_m) e.keypoints_m = *f.keypoints_m;
      e.angles_rad = f.hand_rad;
      e.cf = f.cf;
      c.frames.push_back(std::move(e));
    }
    d.subjects.try_emplace(s.subject, EvalSubject{std::nullopt, core::Hand::right});
    d.clips.push_back(std::move(c));
  }
  return d;
}

}  // namespace graspd::matcher
