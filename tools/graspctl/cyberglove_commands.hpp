// Registration of graspctl's CyberGlove subcommands (each in its own cyberglove_*.cpp).
#pragma once

#include <CLI/CLI.hpp>

namespace graspd::tools {

void add_cyberglove_emulate_command(CLI::App& emulate);  // emulate cyberglove --pty ...
void add_cyberglove_capture_command(CLI::App& app);      // capture --device cyberglove --port P -o FILE
void add_cyberglove_monitor_command(CLI::App& app);      // monitor --device cyberglove --port P

}  // namespace graspd::tools
