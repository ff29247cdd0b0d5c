// PLACEHOLDER until the daemon client commands land: registers nothing. Replace this whole file.
#include "tools/graspctl/commands.hpp"
namespace graspd::tools {
void add_daemon_commands(CLI::App&) {}
}  // namespace graspd::tools
