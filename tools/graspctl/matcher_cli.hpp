// Pieces of graspctl's matcher commands that live in their own files.
#pragma once

#include <CLI/CLI.hpp>

namespace graspd::tools {

void add_tree_info(CLI::App& tree);  // matcher_info.cpp

}  // namespace graspd::tools
