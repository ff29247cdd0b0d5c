// PLACEHOLDER until the gypsy work lands: registers nothing. Replace this whole file.
#include "tools/graspctl/commands.hpp"
namespace graspd::tools {
int decode_gypsy(const DecodeArgs&) { return 2; }
void add_gypsy_commands(CLI::App&, CLI::App&) {}
}  // namespace graspd::tools
