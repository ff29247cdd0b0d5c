// The offline tagger.
#include "matcher/tagger.hpp"

namespace graspd::matcher {

std::vector<Tag> tag_clip(const ClipFrames& clip, std::uint32_t interval) {
  std::vector<Tag> tags;
  if (interval == 0) interval = 1;
  const std::size_t n = clip.frames.size();
  for (std::size_t i = 0; i + 1 < n; i += interval) {
    const ClipFrame& f = clip.frames[i];
    tags.push_back({clip.clip, static_cast<std::int64_t>(i), arm_components(f.arm, clip.frames[i + 1].arm), f.cf, f.hand});
  }
  return tags;
}

}  // namespace graspd::matcher
