// graspctl fuse, live: the glove and the exoskeleton through the capture library's device manager, one Fuser.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/result.hpp"
#include "core/samples.hpp"
#include "drivers/cyberglove/codec.hpp"
#include "drivers/gypsy/codec.hpp"
#include "fusion/fuser.hpp"

namespace graspd::tools {

// Where the live exoskeleton comes from: one of a serial port, a SocketCAN interface, or a candump log played at
// its own pace through the same CAN transport seam (the twin of the interface where the kernel has no CAN).
struct ExoInput {
  std::string serial_port;
  std::string can_interface;
  std::string can_replay;      // candump log
  drivers::gypsy::CanConfig can;  // base id, channels (CAN only)
  int rate_hz = 120;
  bool empty() const { return serial_port.empty() && can_interface.empty() && can_replay.empty(); }
  std::string name() const;    // "--exo-port PATH", "--exo-can IFACE" or "--exo-can-replay FILE"
};

struct LiveFuseArgs {
  std::string glove_port;
  ExoInput exo;
  double seconds = 0.0;  // 0 = until Ctrl-C
};

using FramePrinter = std::function<void(const fusion::FusedFrame&)>;

// The samples of both devices as the capture library's device manager delivers them (capture::DeviceManager: one
// thread each, reopened when lost), collected until stop(). Ctrl-C / SIGTERM set stopping(); so does a port that
// never opens (error() names it).
class DeviceSamples {
 public:
  DeviceSamples(std::string glove_port, std::string exo_port);  // serial exoskeleton
  DeviceSamples(std::string glove_port, ExoInput exo);
  ~DeviceSamples();
  DeviceSamples(const DeviceSamples&) = delete;
  DeviceSamples& operator=(const DeviceSamples&) = delete;
  // Moves the samples collected so far into the vectors (appending), each in arrival order.
  void take(std::vector<core::GloveSample>& glove, std::vector<core::ExoSample>& exo);
  bool stopping() const;
  void stop();                // joins both threads
  std::string error() const;  // a port that never opened, named; empty when none

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Opens the CAN input once to report a missing interface (or an unreadable log) at start-up, naming it.
core::Status check_exo_input(const ExoInput& exo);

// Runs until stopped; returns the exit code (1 when a port never opened, with its message on stderr).
int run_fuse_live(fusion::Fuser& fuser, const LiveFuseArgs& args, const FramePrinter& print);

// `graspctl calibrate` (cmd_fusion_calibrate.cpp).
void add_calibrate_command(CLI::App& app);

}  // namespace graspd::tools
