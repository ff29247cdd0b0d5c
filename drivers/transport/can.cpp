// SocketCanTransport: raw AF_CAN socket bound by interface name, filters, SO_TIMESTAMP (see can.hpp).
#include "drivers/transport/can.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <ctime>

#include "drivers/transport/fd_io.hpp"

namespace graspd::drivers::transport {
namespace {

core::Error can_error(const std::string& iface, const char* call, int e) {
  std::string what = std::strerror(e);
  if (e == EAFNOSUPPORT || e == EPROTONOSUPPORT) what = "SocketCAN not available in this kernel (" + what + ")";
  return core::make_error(iface + ": " + call + ": " + what, e);
}

core::Nanos realtime_now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<core::Nanos>(ts.tv_sec) * core::kNsPerSec + ts.tv_nsec;
}

// How long ago the kernel stamped the frame (SO_TIMESTAMP, CLOCK_REALTIME), or 0 without a stamp: the arrival
// time on the injected clock is then now − age.
core::Nanos frame_age_ns(msghdr& msg) {
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMP) continue;
    timeval tv{};
    std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
    const core::Nanos stamp = static_cast<core::Nanos>(tv.tv_sec) * core::kNsPerSec + tv.tv_usec * core::kNsPerUs;
    return std::max<core::Nanos>(0, realtime_now_ns() - stamp);
  }
  return 0;
}

core::Status set_filters(int fd, const std::vector<CanFilter>& filters, const std::string& iface) {
  if (filters.empty()) return core::ok_status();
  std::vector<can_filter> raw;
  for (const auto& f : filters) {
    can_filter k{};
    k.can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0U);
    k.can_mask = (f.mask & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK)) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    raw.push_back(k);
  }
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, raw.data(),
                   static_cast<socklen_t>(raw.size() * sizeof(can_filter))) != 0) {
    return can_error(iface, "setsockopt(CAN_RAW_FILTER)", errno);
  }
  return core::ok_status();
}

}  // namespace

core::Result<std::unique_ptr<SocketCanTransport>> SocketCanTransport::open(const std::string& interface,
                                                                           std::vector<CanFilter> filters,
                                                                           const core::Clock& clock) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    return core::make_error("'" + interface + "': not a valid CAN interface name", EINVAL);
  }
  const int fd = ::socket(AF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) return can_error(interface, "socket(AF_CAN, SOCK_RAW, CAN_RAW)", errno);
  auto fail = [fd](core::Error e) {
    ::close(fd);
    return e;
  };
  const unsigned index = ::if_nametoindex(interface.c_str());
  if (index == 0) return fail(core::make_error(interface + ": if_nametoindex: no such CAN interface", ENODEV));
  if (auto st = set_filters(fd, filters, interface); !st) return fail(st.error());
  const int on = 1;
  (void)::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on);  // best effort: else stamp at read
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return fail(can_error(interface, "bind", errno));
  return std::unique_ptr<SocketCanTransport>(new SocketCanTransport(interface, fd, clock));
}

SocketCanTransport::SocketCanTransport(std::string interface, int fd, const core::Clock& clock)
    : interface_(std::move(interface)), fd_(fd), clock_(clock) {}

SocketCanTransport::~SocketCanTransport() {
  if (fd_ >= 0) ::close(fd_);
}

IoResult SocketCanTransport::read_frame(CanFrame& out, core::Nanos timeout_ns) {
  const core::Nanos deadline = core::monotonic_now_ns() + (timeout_ns > 0 ? timeout_ns : 0);
  for (;;) {
    const core::Nanos left = timeout_ns < 0 ? -1 : std::max<core::Nanos>(0, deadline - core::monotonic_now_ns());
    pollfd p{fd_, POLLIN, 0};
    const int n = ::poll(&p, 1, fd_io::poll_ms(left));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return fd_io::failure(errno, interface_, "poll");
    if (n == 0) return IoResult{IoStatus::timeout, 0, 0, 0, {}};
    can_frame raw{};
    iovec iov{&raw, sizeof raw};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t got = ::recvmsg(fd_, &msg, 0);
    if (got < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (got < 0) return fd_io::failure(errno, interface_, "recvmsg");
    if (static_cast<std::size_t>(got) < sizeof raw) continue;       // not a classic frame
    if (raw.can_id & (CAN_ERR_FLAG | CAN_RTR_FLAG)) continue;        // error and remote frames are skipped
    const core::Nanos host = clock_.now_ns() - frame_age_ns(msg);
    out.extended = (raw.can_id & CAN_EFF_FLAG) != 0;
    out.id = raw.can_id & (out.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    out.dlc = raw.len > 8 ? 8 : raw.len;
    std::memcpy(out.data.data(), raw.data, 8);
    out.host_ns = host;
    IoResult r;
    r.bytes = out.dlc;
    r.host_ns = host;
    return r;
  }
}

IoResult SocketCanTransport::write_frame(const CanFrame& frame) {
  can_frame raw{};
  raw.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U);
  raw.len = frame.dlc > 8 ? 8 : frame.dlc;
  std::memcpy(raw.data, frame.data.data(), 8);
  const core::Nanos deadline = core::monotonic_now_ns() + 100 * core::kNsPerMs;
  for (;;) {
    const ssize_t n = ::write(fd_, &raw, sizeof raw);
    if (n == static_cast<ssize_t>(sizeof raw)) {
      IoResult r;
      r.bytes = raw.len;
      return r;
    }
    if (n >= 0) return fd_io::failure(EIO, interface_, "write (short CAN frame)");
    if (errno == EINTR) continue;
    if (errno != ENOBUFS && errno != EAGAIN) return fd_io::failure(errno, interface_, "write");
    const core::Nanos left = deadline - core::monotonic_now_ns();
    if (left <= 0) return fd_io::failure(ENOBUFS, interface_, "write (transmit queue full for 100 ms)");
    pollfd p{fd_, POLLOUT, 0};
    (void)::poll(&p, 1, fd_io::poll_ms(std::min<core::Nanos>(left, 10 * core::kNsPerMs)));
  }
}

}  // namespace graspd::drivers::transport
