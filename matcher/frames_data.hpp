// Imported frames (matcher/frames_io.hpp) as the matcher's training and evaluation data: tags as `tree build`
// makes them from clips, and evaluation clips as `eval` reads clips. Pure.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/result.hpp"
#include "matcher/eval.hpp"
#include "matcher/frames_io.hpp"
#include "matcher/tag.hpp"

namespace graspd::matcher {

// Every `interval` frames of each sequence that has a next frame, with its context (the sequence's object, the two
// frames' effectors and times). A frame with positions gets arm_components(frame, next); one with arm components
// only, those. Tag clip = the sequence id, frame = the index in the sequence.
std::vector<Tag> tags_from_frames(std::span<const FrameSequence> seqs, std::uint32_t interval);

// One evaluation clip a sequence (id, subject, object name and box), no hand models: imported hand angles are not
// the glove's, so fingertips are not scored and the cf error is that of the cf each method predicts. Errors: a
// sequence with fewer than two frames, hand angle counts that differ.
struct FramesEvalData {
  std::vector<EvalClip> clips;
  EvalSubjects subjects;
};
core::Result<FramesEvalData> eval_data_from_frames(std::span<const FrameSequence> seqs);

}  // namespace graspd::matcher
