// PLACEHOLDER until the recorder work lands: registers nothing. Replace this whole file.
#include "tools/graspctl/commands.hpp"
namespace graspd::tools {
void add_recorder_commands(CLI::App&) {}
}  // namespace graspd::tools
