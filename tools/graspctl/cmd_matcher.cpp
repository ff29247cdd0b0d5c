// PLACEHOLDER until the matcher work lands: registers nothing. Replace this whole file.
#include "tools/graspctl/commands.hpp"
namespace graspd::tools {
void add_matcher_commands(CLI::App&) {}
}  // namespace graspd::tools
