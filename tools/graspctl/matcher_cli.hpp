// Pieces of graspctl's matcher commands that live in their own files.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/result.hpp"
#include "matcher/tag.hpp"

namespace graspd::tools {

void add_tree_info(CLI::App& tree);  // matcher_info.cpp

// Tags every `interval` frames of each DIR/*.clip (recorder clips; stale frames are not tagged). matcher_clips.cpp
core::Result<std::vector<matcher::Tag>> tags_from_clips(const std::string& dir, std::uint32_t interval,
                                                        std::size_t* clips);

}  // namespace graspd::tools
