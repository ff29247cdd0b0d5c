// For tests that run a real CyberGlove or Gypsy driver on a pty slave: the opener both drivers take, opening the
// path as a serial port (115200 8N1, as the drivers expect) at each (re)connect.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "core/result.hpp"
#include "drivers/transport/serial.hpp"

namespace graspd::testing {

inline std::function<core::Result<std::unique_ptr<drivers::transport::ByteTransport>>()> serial_opener(
    const std::string& path) {
  return [path]() -> core::Result<std::unique_ptr<drivers::transport::ByteTransport>> {
    auto port = drivers::transport::SerialPort::open(path, drivers::transport::SerialConfig{});
    if (!port) return port.error();
    return std::unique_ptr<drivers::transport::ByteTransport>(std::move(port.value()));
  };
}

}  // namespace graspd::testing
