// Pieces of graspctl's matcher commands that live in their own files.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/result.hpp"
#include "matcher/move_tree.hpp"
#include "matcher/tag.hpp"
#include "tools/graspctl/matcher_takes.hpp"

namespace graspd::tools {

void add_tree_info(CLI::App& tree);  // matcher_info.cpp

// The blend method's options (matcher::BlendParams), with the same names in `tree build` and `eval`.
void add_blend_options(CLI::App& cmd, matcher::BlendParams& b);  // matcher_info.cpp

// Tags every `interval` frames of the clips select_takes(dir, takes) chooses (DIR/*.clip and DIR/*/*.clip, by
// default each trial's final take; stale frames are not tagged), each tag's clip the file's name from there. Two
// files that are the same take are an error naming both. *selection says what was read and skipped.
// matcher_clips.cpp
core::Result<std::vector<matcher::Tag>> tags_from_clips(const std::string& dir, std::uint32_t interval, Takes takes,
                                                        TakeSelection* selection);

}  // namespace graspd::tools
