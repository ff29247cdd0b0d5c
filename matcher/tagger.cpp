// The offline tagger.
#include "matcher/tagger.hpp"

#include "matcher/context.hpp"

namespace graspd::matcher {

namespace {

// Tags at 0, interval, … where frame_at(i) and frame_at(i + 1) are both given (nullptr: no arm at that frame).
template <class FrameAt>
std::vector<Tag> tag_every(const std::string& clip, std::size_t n, std::uint32_t interval, const ObjectBox* object,
                           FrameAt frame_at) {
  std::vector<Tag> tags;
  if (interval == 0) interval = 1;
  for (std::size_t i = 0; i + 1 < n; i += interval) {
    const ClipFrame* f = frame_at(i);
    const ClipFrame* next = frame_at(i + 1);
    if (f == nullptr || next == nullptr) continue;
    Tag t{clip, static_cast<std::int64_t>(i), arm_components(f->arm, next->arm), f->cf, f->hand, std::nullopt};
    if (object) t.context = context_between(f->arm.wrist_m, next->arm.wrist_m, next->t_ns - f->t_ns, *object);
    tags.push_back(std::move(t));
  }
  return tags;
}

}  // namespace

std::vector<Tag> tag_clip(const ClipFrames& clip, std::uint32_t interval, const ObjectBox* object) {
  return tag_every(clip.clip, clip.frames.size(), interval, object, [&](std::size_t i) { return &clip.frames[i]; });
}

std::vector<Tag> tag_frames(const std::string& clip, std::span<const std::optional<ClipFrame>> frames,
                            std::uint32_t interval, const ObjectBox* object) {
  return tag_every(clip, frames.size(), interval, object,
                   [&](std::size_t i) { return frames[i] ? &*frames[i] : nullptr; });
}

}  // namespace graspd::matcher
