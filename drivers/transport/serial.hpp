// A serial port on termios (real ttys, USB-serial adapters, pty slaves): raw 8-bit clean bytes, poll() timeouts,
// and a vanished device reported as IoStatus::gone.
#pragma once

#include <memory>
#include <string>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/transport/serial_config.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

// Contract:
// - open(): O_RDWR|O_NOCTTY|O_NONBLOCK|O_CLOEXEC; cfmakeraw; CLOCAL|CREAD; no XON/XOFF; the config's baud,
//   framing and flow control; VMIN=0 VTIME=0 (timeouts come from poll). A baud outside the standard table is an
//   error before anything is opened. Works on pty slaves (which accept and ignore the baud). TIOCEXCL while
//   open (cleared again on close). Nothing is flushed: input already queued (e.g. written by an emulator before
//   the driver opened its pty) is delivered; drivers drain stale input themselves with discard_input().
// - read_some(): polls up to timeout_ns (a negative timeout waits forever, 0 does not wait); returns ok with
//   ≥1 byte, timeout, or gone on EOF (read 0), EIO, ENODEV, ENXIO, POLLHUP, POLLERR, POLLNVAL; EINTR is retried
//   with the remaining time. host_ns is the injected clock's time right after the bytes were read.
// - write_all(): loops over partial writes, waiting with poll(POLLOUT) at most write_timeout_ns() in total; a
//   full output queue for that long is an error (status error, errno ETIMEDOUT); EIO/ENODEV/ENXIO/EPIPE → gone.
// - Messages read "<path>: <syscall>: <strerror>" with the step named.
// - After gone the port stays gone; close it and open() again to reconnect.
class SerialPort final : public ByteTransport {
 public:
  static core::Result<std::unique_ptr<SerialPort>> open(
      const std::string& path, const SerialConfig& config,
      const core::Clock& clock = core::MonotonicClock::instance());
  ~SerialPort() override;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  const std::string& name() const override { return path_; }
  IoResult read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) override;
  IoResult write_all(std::span<const std::uint8_t> bytes) override;
  void discard_input() override;  // tcflush(TCIFLUSH)
  int native_handle() const override { return fd_; }

  // Changes the line settings of the open port (e.g. after a baud-rate command to the device).
  core::Status reconfigure(const SerialConfig& config);
  const SerialConfig& config() const { return config_; }
  void set_write_timeout_ns(core::Nanos ns) { write_timeout_ns_ = ns; }
  core::Nanos write_timeout_ns() const { return write_timeout_ns_; }

 private:
  SerialPort(std::string path, int fd, SerialConfig config, const core::Clock& clock);
  std::string path_;
  int fd_ = -1;
  SerialConfig config_;
  const core::Clock& clock_;
  core::Nanos write_timeout_ns_ = 2 * core::kNsPerSec;
};

// Applies raw mode and the config to an open tty fd (shared by SerialPort and the pty slave set-up).
// `who` names the port in messages.
core::Status apply_serial_config(int fd, const SerialConfig& config, const std::string& who);

}  // namespace graspd::drivers::transport
