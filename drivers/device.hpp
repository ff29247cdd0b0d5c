// The device contract every driver implements (gpsd's driver table, Monado's xrt_device, ros2_control's hardware
// interface): open with the start-up sequence, stream samples, health, close. Whoever runs a device (the capture
// library's device manager) holds only this: one loop runs any of them, and each driver's record → sample
// conversion is its own (cyberglove/sample.hpp, gypsy/sample.hpp).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "core/result.hpp"
#include "core/samples.hpp"
#include "core/time.hpp"

namespace graspd::drivers {

// What a device's link did, in the words a client sees (graspd.v1 DeviceState): streaming again, lost, or being
// reopened.
enum class LinkChange { connected, lost, reconnecting };

// Where a device sends what it reads; every call is on the thread that calls the device. A device sends only its
// own kind of sample.
struct DeviceListener {
  std::function<void(const core::GloveSample&)> on_glove;
  std::function<void(const core::ExoSample&)> on_exo;
  // A change of the link and why ("handshake ok on /dev/ttyUSB0", "silent: no frame"). log = false: the driver's
  // own log has said it already (a suit whose port stays open while its frames stop).
  std::function<void(LinkChange change, const std::string& message, bool log)> on_link;
};

// A device's counts since it was made, across its reopens (graspd.v1 DeviceHealth).
struct DeviceCounters {
  double rate_hz = 0.0;               // samples per second over the last second or more
  std::uint64_t samples = 0;          // good records / frames delivered
  std::uint64_t resyncs = 0;
  std::uint64_t discarded_bytes = 0;  // bytes that made no good sample
  std::uint64_t errors = 0;           // bad records / frames, error replies, failed reopens inside the driver
  std::uint64_t gaps = 0;             // device-counter discontinuities (where the device has a counter)
  std::uint64_t reconnects = 0;       // reopens after a loss that streamed again
};

class Device {
 public:
  virtual ~Device() = default;

  virtual std::string_view kind() const = 0;  // "cyberglove" | "gypsy"

  // True while the device needs open() before it can stream: not opened yet, or closed after a loss it does not
  // mend by itself.
  virtual bool needs_open() const = 0;
  // Opens the transport and runs the device's start-up sequence. The error names the port, the step and the
  // reason ("/dev/ttyUSB0: open: No such file or directory"); the caller retries.
  virtual core::Status open() = 0;
  // Streams for at most about timeout_ns: samples and link changes go to the listener. An error: the device was
  // lost and could not be mended (it is closed; open() again after a pause), the message naming why.
  virtual core::Status poll(core::Nanos timeout_ns) = 0;
  // Samples are arriving (for the periodic health report).
  virtual bool streaming() const = 0;
  virtual DeviceCounters counters() const = 0;
  // The port or interface last opened ("" before the first open).
  virtual std::string port() const = 0;
  // Ends streaming (the glove is told to stop) and closes the transport.
  virtual void close() = 0;
};

}  // namespace graspd::drivers
