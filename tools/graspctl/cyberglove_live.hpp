// Shared pieces of graspctl's CyberGlove commands: SIGINT/SIGTERM stop flag, serial-port opener for the driver,
// and the subject file's glove calibration (angles_rad).
#pragma once

#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "drivers/cyberglove/codec.hpp"
#include "drivers/cyberglove/driver.hpp"

namespace graspd::tools::cyberglove_cli {

// Set by SIGINT / SIGTERM once install_stop_signals() ran.
std::atomic<bool>& stop_requested();
void install_stop_signals();

// Opens `path` as a 115200 8N1 serial port (real tty or pty slave).
drivers::cyberglove::TransportOpener serial_opener(const std::string& path);

// Per-sensor angle = gain_rad × (raw − offset), from the [glove] table of a subject file.
struct GloveCalibration {
  std::vector<double> offset;
  std::vector<double> gain_rad;
  // Angles for a record; empty when the record's sensor count does not match.
  std::vector<double> angles(const drivers::cyberglove::Record& r) const;
};
core::Result<GloveCalibration> load_glove_calibration(const std::string& path);

// Prints `message` to stderr as "graspctl: <message>" and throws CLI::RuntimeError(code).
[[noreturn]] void fail(const std::string& message, int code = 1);

}  // namespace graspd::tools::cyberglove_cli
