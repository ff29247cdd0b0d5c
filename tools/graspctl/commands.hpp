// graspctl's subcommand families. Each is defined in its own cmd_*.cpp; main.cpp wires them together.
// A command that fails throws CLI::RuntimeError(exit_code) after printing a message that names what failed.
#pragma once

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace graspd::tools {

// `graspctl decode --device D ...`: the options of every device; each device reads the ones it knows.
struct DecodeArgs {
  std::string device;                  // cyberglove | gypsy
  std::string input = "-";             // file (raw bytes or a capture) or - for stdin
  std::optional<std::string> port;     // live port instead of a file
  double seconds = 0.0;                // with --port: stop after this long (0 = until interrupted)
  // cyberglove
  int sensors = 22;
  bool timestamp = false;
  bool status = false;
  bool hires = false;
  std::optional<std::string> calibration;  // subject file: adds angles_rad
  // gypsy
  bool can = false;
};

int decode_cyberglove(const DecodeArgs& args);  // cmd_cyberglove.cpp
int decode_gypsy(const DecodeArgs& args);       // cmd_gypsy.cpp

void add_cyberglove_commands(CLI::App& app, CLI::App& emulate);  // emulate cyberglove, capture, monitor
void add_gypsy_commands(CLI::App& app, CLI::App& emulate);       // emulate gypsy
void add_matcher_commands(CLI::App& app);                        // tree build|info, match, eval
void add_fusion_commands(CLI::App& app);                         // fuse, calibrate
void add_recorder_commands(CLI::App& app);                       // session, clip
void add_sim_commands(CLI::App& app, CLI::App& emulate);         // emulate subject, sim
void add_daemon_commands(CLI::App& app);                         // status, watch, object set, tree load (via graspd)
void add_import_commands(CLI::App& app);                         // import qualisys|bvh

// True when stdout is a terminal (progress is shown only then).
bool stdout_is_terminal();
bool stderr_is_terminal();

}  // namespace graspd::tools
