// `graspctl session ...`: registration point for the guided recording sessions (being written this session).
#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/recorder_commands.hpp"

namespace graspd::tools {
void add_session_commands(CLI::App&) {}
}  // namespace graspd::tools
