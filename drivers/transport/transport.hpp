// The transport seam: moves bytes (serial, pty, hid, usb, replay, fake) or CAN frames, nothing else.
// Every driver runs unchanged on every transport. Errors are values; a vanished device is IoStatus::gone.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "core/time.hpp"

namespace graspd::drivers::transport {

enum class IoStatus {
  ok,       // bytes moved (read: at least one)
  timeout,  // nothing arrived within the timeout
  gone,     // EOF, EIO, ENODEV, hangup, end of a replay: the device is not there; reconnect
  error,    // anything else; message says what
};

const char* to_string(IoStatus s);

struct IoResult {
  IoStatus status = IoStatus::ok;
  std::size_t bytes = 0;      // bytes read or written
  core::Nanos host_ns = 0;    // host CLOCK_MONOTONIC when the bytes arrived (replay: the capture's time)
  int error = 0;              // errno where there is one
  std::string message;        // names the transport and the call that failed
};

// Error messages (IoResult::message and the open functions' errors) read "NAME: CALL: REASON", NAME being the
// port path or interface (name()), e.g. "/dev/ttyUSB0: open: No such file or directory". They already say the
// path and the step, so a caller adds only what the transport cannot know (the device's name, the driver) and
// repeats neither.

// A byte stream to or from one device.
class ByteTransport {
 public:
  virtual ~ByteTransport() = default;
  // The port path or a description ("/dev/ttyUSB0", "replay:foo.cap"); every message about it uses this.
  virtual const std::string& name() const = 0;
  // Waits up to timeout_ns for input and returns what is there (at most into.size() bytes).
  virtual IoResult read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) = 0;
  // Writes every byte or fails.
  virtual IoResult write_all(std::span<const std::uint8_t> bytes) = 0;
  // Throws away input that has arrived and not been read.
  virtual void discard_input() = 0;
  // A pollable file descriptor, or -1 when there is none.
  virtual int native_handle() const { return -1; }
};

// A classic CAN frame (11- or 29-bit id, up to 8 data bytes).
struct CanFrame {
  std::uint32_t id = 0;       // without flag bits
  bool extended = false;      // 29-bit id
  std::uint8_t dlc = 0;       // 0..8
  std::array<std::uint8_t, 8> data{};
  core::Nanos host_ns = 0;    // arrival (or capture) time
};

class CanTransport {
 public:
  virtual ~CanTransport() = default;
  virtual const std::string& name() const = 0;  // interface name ("can0") or a description
  virtual IoResult read_frame(CanFrame& out, core::Nanos timeout_ns) = 0;
  virtual IoResult write_frame(const CanFrame& frame) = 0;
};

}  // namespace graspd::drivers::transport
