// PLACEHOLDER until the cyberglove work lands: registers nothing. Replace this whole file.
#include "tools/graspctl/commands.hpp"
namespace graspd::tools {
int decode_cyberglove(const DecodeArgs&) { return 2; }
void add_cyberglove_commands(CLI::App&, CLI::App&) {}
}  // namespace graspd::tools
