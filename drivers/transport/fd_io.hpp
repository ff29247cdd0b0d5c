// Shared poll()-based read/write loops for file-descriptor transports (serial ports, pty masters, sockets):
// the timeout, EINTR and "device gone" rules of transport.hpp in one place.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "core/time.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport::fd_io {

// errno values that mean the device is not there any more.
bool is_gone_errno(int e);

// poll() timeout in ms for a remaining time in ns: rounded up, −1 for "forever" (negative), capped to int.
int poll_ms(core::Nanos remaining_ns);

// Waits up to timeout_ns (negative: forever) for input on fd and reads what is there. host_ns from `clock`
// right after the read. `who` names the transport in messages ("<who>: read: <strerror>").
IoResult read_some(int fd, std::span<std::uint8_t> into, core::Nanos timeout_ns, const core::Clock& clock,
                   const std::string& who);

// Writes every byte, waiting for POLLOUT at most timeout_ns in total (then error, ETIMEDOUT).
IoResult write_all(int fd, std::span<const std::uint8_t> bytes, core::Nanos timeout_ns, const std::string& who);

// An IoResult for a failed syscall: gone for is_gone_errno, else error; message "<who>: <call>: <strerror>".
IoResult failure(int e, const std::string& who, const char* call);

}  // namespace graspd::drivers::transport::fd_io
