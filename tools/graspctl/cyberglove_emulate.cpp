// `graspctl emulate cyberglove --pty`: a CyberGlove on a pseudo-terminal; prints the slave path first, runs until
// SIGINT / SIGTERM.
#include <iostream>
#include <memory>

#include "drivers/cyberglove/emulator.hpp"
#include "drivers/transport/pty.hpp"
#include "tools/graspctl/cyberglove_commands.hpp"
#include "tools/graspctl/cyberglove_live.hpp"

namespace graspd::tools {

namespace cg = drivers::cyberglove;
using cyberglove_cli::fail;

namespace {

struct EmulateArgs {
  bool pty = false;
  int sensors = 22;
  double rate_hz = 100.0;
  bool left = false;
  bool hires = false;
  bool unplugged = false;
  std::string motion;
};

void run_emulate(const EmulateArgs& args) {
  if (!args.pty) fail("emulate cyberglove: --pty is required (the only way to serve the emulator for now)", 2);
  cg::EmulatorConfig cfg;
  cfg.sensors = args.sensors;
  cfg.rate_hz = args.rate_hz;
  cfg.right_hand = !args.left;
  cfg.hires = args.hires;
  cfg.plugged = !args.unplugged;
  if (!args.motion.empty()) {
    auto motion = cg::load_motion_file(args.motion, args.hires ? 22 : args.sensors);
    if (!motion) fail("emulate cyberglove: --motion: " + motion.error().message);
    cfg.motion = std::move(motion.value());
  }
  auto pty = drivers::transport::PtyPair::open();
  if (!pty) fail("emulate cyberglove: " + pty.error().message);
  cyberglove_cli::install_stop_signals();
  std::cout << (*pty)->slave_path() << std::endl;  // the first line, flushed: scripts read it
  cg::GloveEmulator emulator(cfg, core::monotonic_now_ns());
  auto s = cg::run_emulator(**pty, emulator, cyberglove_cli::stop_requested());
  if (!s) fail("emulate cyberglove: " + s.error().message);
}

}  // namespace

void add_cyberglove_emulate_command(CLI::App& emulate) {
  auto args = std::make_shared<EmulateArgs>();
  auto* cmd = emulate.add_subcommand("cyberglove", "Emulate a CyberGlove (binary protocol) on a pty; prints the pty's "
                                                   "path as the first line of stdout; runs until SIGINT/SIGTERM");
  cmd->add_flag("--pty", args->pty, "Serve on a new pseudo-terminal (required)");
  cmd->add_option("--sensors", args->sensors, "Sensors in the glove")->check(CLI::IsMember({18, 22}))
      ->capture_default_str();
  cmd->add_option("--rate", args->rate_hz, "Initial sample rate in Hz (the driver's T command overrides it)")
      ->check(CLI::Range(0.1, 1000.0))->capture_default_str();
  cmd->add_flag("--left", args->left, "A left-hand glove (?R answers 0)");
  cmd->add_flag("--hires", args->hires, "CyberGlove III: also answers 1eu / 1S with the 61-byte USB stream");
  cmd->add_flag("--unplugged", args->unplugged, "The glove is not plugged into the box (?G = 1, records carry eg)");
  cmd->add_option("--motion", args->motion, "JSON-lines file: one array of raw sensor values per line, cycled "
                                            "(default: a built-in open-close cycle)");
  cmd->callback([args] { run_emulate(*args); });
}

}  // namespace graspd::tools
