// `graspctl clip replay`: registration point (being written this session).
#include "tools/graspctl/commands.hpp"
#include "tools/graspctl/recorder_commands.hpp"

namespace graspd::tools {
void add_clip_replay(CLI::App&) {}
}  // namespace graspd::tools
