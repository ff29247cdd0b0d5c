// PtyPair: posix_openpt master for emulators, raw-mode slave for drivers (see pty.hpp).
#include "drivers/transport/pty.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <thread>

#include "drivers/transport/fd_io.hpp"
#include "drivers/transport/serial.hpp"

namespace graspd::drivers::transport {
namespace {

core::Error pty_error(const char* call, int e) {
  return core::make_error(std::string("pty: ") + call + ": " + std::strerror(e), e);
}

}  // namespace

core::Result<std::unique_ptr<PtyPair>> PtyPair::open(const core::Clock& clock) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master < 0) return pty_error("posix_openpt", errno);
  auto fail = [master](const char* call) {
    const int e = errno;
    ::close(master);
    return pty_error(call, e);
  };
  if (::grantpt(master) != 0) return fail("grantpt");
  if (::unlockpt(master) != 0) return fail("unlockpt");
  char name[PATH_MAX];
  if (::ptsname_r(master, name, sizeof name) != 0) return fail("ptsname_r");
  if (::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK) != 0) return fail("fcntl(O_NONBLOCK)");
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (slave < 0) return fail("open slave");
  if (auto st = apply_serial_config(slave, SerialConfig{}, name); !st) {
    ::close(slave);
    ::close(master);
    return st.error();
  }
  return std::unique_ptr<PtyPair>(new PtyPair(master, slave, name, clock));
}

PtyPair::PtyPair(int master_fd, int slave_fd, std::string slave_path, const core::Clock& clock)
    : master_fd_(master_fd), slave_fd_(slave_fd), slave_path_(std::move(slave_path)),
      name_("pty:" + slave_path_), clock_(clock) {}

PtyPair::~PtyPair() { close(); }

IoResult PtyPair::read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) {
  if (master_fd_ < 0) return fd_io::failure(EBADF, name_, "read (pty closed)");
  return fd_io::read_some(master_fd_, into, timeout_ns, clock_, name_);
}

IoResult PtyPair::write_all(std::span<const std::uint8_t> bytes) {
  if (master_fd_ < 0) return fd_io::failure(EBADF, name_, "write (pty closed)");
  return fd_io::write_all(master_fd_, bytes, write_timeout_ns_, name_);
}

void PtyPair::discard_input() {
  if (master_fd_ >= 0) ::tcflush(master_fd_, TCIFLUSH);
}

void PtyPair::release_slave() {
  if (slave_fd_ >= 0) ::close(slave_fd_);
  slave_fd_ = -1;
}

bool PtyPair::wait_drained(core::Nanos timeout_ns) {
  if (master_fd_ < 0) return false;
  const bool temporary = slave_fd_ < 0;
  const int fd = temporary ? ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC) : slave_fd_;
  if (fd < 0) return false;
  // poll() on the slave flushes the kernel's pending flip buffer into the line discipline before it answers
  // (n_tty_poll), so "no POLLIN" means every byte written on the master has been read by the driver.
  const core::Nanos deadline = core::monotonic_now_ns() + timeout_ns;
  bool drained = false;
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, 0);
    if (n < 0 && errno != EINTR) break;
    if (n == 0) {
      drained = true;
      break;
    }
    if (core::monotonic_now_ns() >= deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (temporary) ::close(fd);
  return drained;
}

void PtyPair::close_when_drained(core::Nanos timeout_ns) {
  (void)wait_drained(timeout_ns);
  close();
}

void PtyPair::close() {
  release_slave();
  if (master_fd_ >= 0) ::close(master_fd_);
  master_fd_ = -1;
}

}  // namespace graspd::drivers::transport
