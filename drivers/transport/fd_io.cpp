// poll()-based read/write loops shared by the file-descriptor transports (see fd_io.hpp).
#include "drivers/transport/fd_io.hpp"

#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>

namespace graspd::drivers::transport::fd_io {

bool is_gone_errno(int e) { return e == EIO || e == ENODEV || e == ENXIO || e == EPIPE || e == ENETDOWN; }

int poll_ms(core::Nanos remaining_ns) {
  if (remaining_ns < 0) return -1;
  const core::Nanos ms = (remaining_ns + core::kNsPerMs - 1) / core::kNsPerMs;
  return ms > INT_MAX ? INT_MAX : static_cast<int>(ms);
}

IoResult failure(int e, const std::string& who, const char* call) {
  IoResult r;
  r.status = is_gone_errno(e) ? IoStatus::gone : IoStatus::error;
  r.error = e;
  r.message = who + ": " + call + ": " + std::strerror(e);
  return r;
}

namespace {

IoResult hangup(const std::string& who, short revents) {
  IoResult r;
  r.status = IoStatus::gone;
  r.error = EIO;
  const char* what = (revents & POLLNVAL) ? "POLLNVAL (descriptor closed)"
                     : (revents & POLLERR) ? "POLLERR" : "POLLHUP (peer hung up)";
  r.message = who + ": poll: " + what;
  return r;
}

core::Nanos remaining(core::Nanos deadline_ns, core::Nanos timeout_ns) {
  if (timeout_ns < 0) return -1;
  const core::Nanos left = deadline_ns - core::monotonic_now_ns();
  return left > 0 ? left : 0;
}

}  // namespace

IoResult read_some(int fd, std::span<std::uint8_t> into, core::Nanos timeout_ns, const core::Clock& clock,
                   const std::string& who) {
  if (into.empty()) {  // read(fd, p, 0) returns 0, which would look like end of file
    IoResult r;
    r.status = IoStatus::error;
    r.error = EINVAL;
    r.message = who + ": read: empty buffer";
    return r;
  }
  const core::Nanos deadline = core::monotonic_now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int n = ::poll(&p, 1, poll_ms(remaining(deadline, timeout_ns)));
    if (n < 0) {
      if (errno == EINTR) continue;
      return failure(errno, who, "poll");
    }
    if (n == 0) {
      IoResult r;
      r.status = IoStatus::timeout;
      return r;
    }
    if (p.revents & POLLIN) {
      const ssize_t got = ::read(fd, into.data(), into.size());
      if (got > 0) {
        IoResult r;
        r.bytes = static_cast<std::size_t>(got);
        r.host_ns = clock.now_ns();
        return r;
      }
      if (got == 0) {
        IoResult r;
        r.status = IoStatus::gone;
        r.message = who + ": read: end of file";
        return r;
      }
      if (errno == EINTR || errno == EAGAIN) {
        if (timeout_ns >= 0 && remaining(deadline, timeout_ns) == 0) return IoResult{IoStatus::timeout, 0, 0, 0, {}};
        continue;
      }
      return failure(errno, who, "read");
    }
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) return hangup(who, p.revents);
  }
}

IoResult write_all(int fd, std::span<const std::uint8_t> bytes, core::Nanos timeout_ns, const std::string& who) {
  const core::Nanos deadline = core::monotonic_now_ns() + timeout_ns;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno != EAGAIN) {
      IoResult r = failure(errno, who, "write");
      r.bytes = done;
      return r;
    }
    const core::Nanos left = deadline - core::monotonic_now_ns();
    pollfd p{fd, POLLOUT, 0};
    const int ready = left > 0 ? ::poll(&p, 1, poll_ms(left)) : 0;
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) return failure(errno, who, "poll");
    if (ready == 0) {
      IoResult r = failure(ETIMEDOUT, who, "write (output queue full)");
      r.status = IoStatus::error;
      r.bytes = done;
      return r;
    }
    if (!(p.revents & POLLOUT) && (p.revents & (POLLHUP | POLLERR | POLLNVAL))) {
      IoResult r = hangup(who, p.revents);
      r.bytes = done;
      return r;
    }
  }
  IoResult r;
  r.bytes = done;
  return r;
}

}  // namespace graspd::drivers::transport::fd_io
