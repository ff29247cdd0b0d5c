// PLACEHOLDER until the fusion work lands: registers nothing. Replace this whole file.
#include "tools/graspctl/commands.hpp"
namespace graspd::tools {
void add_fusion_commands(CLI::App&) {}
}  // namespace graspd::tools
