// SocketCAN: a CanTransport on a raw AF_CAN socket bound to one interface by name, with optional id filters.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

// A receive filter, as CAN_RAW_FILTER: a frame passes when (frame id & mask) == (id & mask) and its
// extended flag equals `extended`.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0x7FF;
  bool extended = false;
};

// Contract:
// - open(): socket(AF_CAN, SOCK_RAW|SOCK_NONBLOCK|SOCK_CLOEXEC, CAN_RAW), filters, SO_TIMESTAMP, bind to
//   if_nametoindex(interface). On a kernel without CAN, socket() fails with EAFNOSUPPORT: open() returns the
//   error value "<if>: socket(AF_CAN, SOCK_RAW, CAN_RAW): SocketCAN not available in this kernel (...)",
//   code EAFNOSUPPORT. An unknown interface: "<if>: if_nametoindex: no such CAN interface", code ENODEV.
// - read_frame(): poll up to timeout_ns; ok with one frame; host_ns from SO_TIMESTAMP converted to the
//   injected clock's timeline when the kernel gives one, else the clock's time at read. ENETDOWN, ENODEV,
//   ENXIO → gone. Error frames and remote frames are skipped (not returned).
// - write_frame(): one frame; a full queue (ENOBUFS/EAGAIN) waits with poll(POLLOUT) up to 100 ms, then error.
class SocketCanTransport final : public CanTransport {
 public:
  static core::Result<std::unique_ptr<SocketCanTransport>> open(
      const std::string& interface, std::vector<CanFilter> filters = {},
      const core::Clock& clock = core::MonotonicClock::instance());
  ~SocketCanTransport() override;
  SocketCanTransport(const SocketCanTransport&) = delete;
  SocketCanTransport& operator=(const SocketCanTransport&) = delete;

  const std::string& name() const override { return interface_; }
  IoResult read_frame(CanFrame& out, core::Nanos timeout_ns) override;
  IoResult write_frame(const CanFrame& frame) override;
  int native_handle() const { return fd_; }

 private:
  SocketCanTransport(std::string interface, int fd, const core::Clock& clock);
  std::string interface_;
  int fd_ = -1;
  const core::Clock& clock_;
};

}  // namespace graspd::drivers::transport
