// PLACEHOLDER until the sim work lands: registers nothing. Replace this whole file.
#include "tools/graspctl/commands.hpp"
namespace graspd::tools {
void add_sim_commands(CLI::App&, CLI::App&) {}
}  // namespace graspd::tools
