// A pseudo-terminal pair for emulators: the emulator holds the master (a ByteTransport), the driver opens
// slave_path() as an ordinary serial port.
#pragma once

#include <memory>
#include <string>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

// Contract:
// - open(): posix_openpt(O_RDWR|O_NOCTTY|O_CLOEXEC), grantpt, unlockpt; the slave is put in raw mode (no echo,
//   no line discipline, no XON/XOFF, no CR/LF mapping) so every byte passes unchanged both ways.
// - The pair keeps one slave fd open of its own while `hold_slave` (the default). Why: on Linux, while no slave
//   fd is open, reads on the master fail with EIO, and the raw termios set here must survive the window
//   between open() and the driver's open, and a driver's close/re-open (its reconnects). Consequence: while
//   held, the master never sees the driver close (reads just time out). release_slave() drops the held fd; after
//   that, when the last slave fd closes, master reads return gone.
// - Closing the master (close() or the destructor) hangs up the slave: a SerialPort on the slave sees gone
//   (EIO / POLLHUP) — this is how an emulator "unplugs" its device.
// - Bytes written by the master while nobody reads the slave stay queued in the kernel (about 4 KiB), as on
//   a real line with the host not reading; beyond that write_all times out (bounded by write_timeout_ns).
class PtyPair final : public ByteTransport {
 public:
  static core::Result<std::unique_ptr<PtyPair>> open(const core::Clock& clock = core::MonotonicClock::instance());
  ~PtyPair() override;
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;

  // The path the driver opens, e.g. "/dev/pts/3".
  const std::string& slave_path() const { return slave_path_; }
  // "pty:<slave path>"
  const std::string& name() const override { return name_; }
  IoResult read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) override;
  IoResult write_all(std::span<const std::uint8_t> bytes) override;
  void discard_input() override;
  int native_handle() const override { return master_fd_; }

  void release_slave();  // see the contract above
  void close();          // closes the master now: the slave side sees gone
  // Linux discards what the slave has not read yet when the master closes. This waits (bounded) until the
  // slave's input queue is empty — the driver has read every byte written — and reports whether it got there.
  bool wait_drained(core::Nanos timeout_ns);
  // wait_drained(timeout_ns), then close(): the end of a replay, where the driver must see every byte first.
  void close_when_drained(core::Nanos timeout_ns = core::kNsPerSec);
  bool is_open() const { return master_fd_ >= 0; }
  void set_write_timeout_ns(core::Nanos ns) { write_timeout_ns_ = ns; }

 private:
  PtyPair(int master_fd, int slave_fd, std::string slave_path, const core::Clock& clock);
  int master_fd_ = -1;
  int slave_fd_ = -1;
  std::string slave_path_;
  std::string name_;
  const core::Clock& clock_;
  core::Nanos write_timeout_ns_ = 2 * core::kNsPerSec;
};

}  // namespace graspd::drivers::transport
