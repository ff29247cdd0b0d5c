// graspctl: the command-line tool for lab operators and developers (decode, emulate, capture, tree, clip, ...).
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>
#include <spdlog/cfg/helpers.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "core/version.hpp"
#include "tools/graspctl/commands.hpp"

namespace graspd::tools {

bool stdout_is_terminal() { return isatty(STDOUT_FILENO) == 1; }
bool stderr_is_terminal() { return isatty(STDERR_FILENO) == 1; }

namespace {

void add_decode_command(CLI::App& app) {
  auto args = std::make_shared<DecodeArgs>();
  auto* cmd = app.add_subcommand("decode", "Decode device bytes (raw file, capture file, stdin or a live port) "
                                           "to one JSON object per record; totals go to stderr");
  cmd->add_option("--device", args->device, "Device family")->required()->check(CLI::IsMember({"cyberglove", "gypsy"}));
  cmd->add_option("input", args->input, "Raw byte file or graspd capture file, - for stdin")->capture_default_str();
  cmd->add_option("--port", args->port, "Run the live driver on this serial port (gypsy --can: this CAN interface) instead of "
                 "reading a file; exits 1 when the port never opens");
  cmd->add_option("--seconds", args->seconds, "With --port: stop after this many seconds (0 = until Ctrl-C)");
  cmd->add_option("--sensors", args->sensors, "cyberglove: sensors per record")->check(CLI::IsMember({18, 22}))
      ->capture_default_str();
  cmd->add_flag("--timestamp", args->timestamp, "cyberglove: records carry the 5-byte timestamp (D 1)");
  cmd->add_flag("--status", args->status, "cyberglove: records carry the status byte (U 1)");
  cmd->add_flag("--hires", args->hires, "cyberglove: CyberGlove III 61-byte high-resolution records");
  cmd->add_option("--calibration", args->calibration, "cyberglove: subject file; adds angles_rad to each record");
  cmd->add_flag("--can", args->can, "gypsy: input is a candump log of the CAN frame set");
  cmd->callback([args] {
    const int rc = args->device == "gypsy" ? decode_gypsy(*args) : decode_cyberglove(*args);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace
}  // namespace graspd::tools

int main(int argc, char** argv) {
  using namespace graspd::tools;
  CLI::App app{"graspctl: decode, emulate, capture and inspect graspd devices, trees and clips"};
  app.set_version_flag("--version", std::string("graspctl ") + graspd::core::kVersion);
  app.require_subcommand(1);
  std::string log_level = "warn";
  app.add_option("--log-level", log_level,
                 "trace (raw device bytes) | debug | info | warn | error | critical | off; anything else is refused")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  app.parse_complete_callback([&log_level] {
    auto logger = spdlog::stderr_color_mt("graspctl");
    spdlog::set_default_logger(logger);
    spdlog::set_level(spdlog::level::from_str(log_level));
  });

  auto* emulate = app.add_subcommand("emulate", "Run a device emulator on a pty that speaks the real wire protocol");
  emulate->require_subcommand(1);
  add_decode_command(app);
  add_cyberglove_commands(app, *emulate);
  add_gypsy_commands(app, *emulate);
  add_matcher_commands(app);
  add_fusion_commands(app);
  add_recorder_commands(app);
  add_sim_commands(app, *emulate);
  add_daemon_commands(app);
  add_import_commands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "graspctl: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
