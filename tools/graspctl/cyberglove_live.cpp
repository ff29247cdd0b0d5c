// graspctl CyberGlove helpers: stop signals, the serial opener and the subject file's glove calibration.
#include "tools/graspctl/cyberglove_live.hpp"

#include <csignal>
#include <iostream>

#include <CLI/CLI.hpp>

#include "core/subject.hpp"
#include "drivers/transport/serial.hpp"

namespace graspd::tools::cyberglove_cli {

std::atomic<bool>& stop_requested() {
  static std::atomic<bool> flag{false};
  return flag;
}

namespace {
void on_stop_signal(int) { stop_requested().store(true); }
}  // namespace

void install_stop_signals() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

drivers::cyberglove::TransportOpener serial_opener(const std::string& path) {
  return [path]() -> core::Result<std::unique_ptr<drivers::transport::ByteTransport>> {
    auto port = drivers::transport::SerialPort::open(path, drivers::transport::SerialConfig{});
    if (!port) return port.error();
    return std::unique_ptr<drivers::transport::ByteTransport>(std::move(port.value()));
  };
}

std::vector<double> GloveCalibration::angles(const drivers::cyberglove::Record& r) const {
  std::vector<double> out;
  if (r.count != offset.size() || r.count != gain_rad.size()) return out;
  for (std::size_t i = 0; i < r.count; ++i) out.push_back(gain_rad[i] * (static_cast<double>(r.raw[i]) - offset[i]));
  return out;
}

core::Result<GloveCalibration> load_glove_calibration(const std::string& path) {
  auto subject = core::load_subject(path);  // core's loader validates the whole file; errors name the key
  if (!subject) return subject.error();
  return GloveCalibration{subject->glove.offset, subject->glove.gain_rad};
}

void fail(const std::string& message, int code) {
  std::cerr << "graspctl: " << message << "\n";
  throw CLI::RuntimeError(code);
}

}  // namespace graspd::tools::cyberglove_cli
