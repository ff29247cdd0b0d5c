// systemd integration without libsystemd: sd_notify datagrams to $NOTIFY_SOCKET, the watchdog interval, and
// the listening sockets of socket activation ($LISTEN_PID / $LISTEN_FDS / $LISTEN_FDNAMES, fds from 3).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "core/time.hpp"

namespace graspd::daemon {

// Sends `state` ("READY=1\nSTATUS=...") to $NOTIFY_SOCKET. Not running under systemd ($NOTIFY_SOCKET unset) is
// success with nothing sent; returns false in `sent` then. Abstract sockets ("@name") are supported.
struct NotifyResult {
  bool sent = false;
};
core::Result<NotifyResult> sd_notify(const std::string& state);

// The interval at which WATCHDOG=1 must be sent ($WATCHDOG_USEC, when $WATCHDOG_PID is unset or ours), or none.
std::optional<core::Nanos> watchdog_interval_ns();

struct ActivatedSocket {
  int fd = -1;
  int family = 0;         // AF_UNIX, AF_INET, AF_INET6
  std::string name;       // from $LISTEN_FDNAMES, or "" when absent
  std::string address;    // for logs: the Unix path or "ip:port"
};

// The sockets passed by systemd socket activation, when $LISTEN_PID is this process. Sets FD_CLOEXEC on them and
// unsets the variables (so children do not inherit them). Fails naming the fd when one is not a listening stream
// socket.
core::Result<std::vector<ActivatedSocket>> take_activated_sockets();

}  // namespace graspd::daemon
