// Test helpers: read an exact number of bytes from a ByteTransport within a deadline.
#pragma once

#include <cstdint>
#include <vector>

#include "core/time.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport::testing {

// Reads until `count` bytes arrived, the transport stops being ok/timeout, or deadline_ns passes (real time).
// The last non-ok status is left in *last when given.
inline std::vector<std::uint8_t> read_exactly(ByteTransport& t, std::size_t count,
                                              core::Nanos deadline_ns = 2 * core::kNsPerSec,
                                              IoStatus* last = nullptr) {
  std::vector<std::uint8_t> out;
  std::uint8_t buf[4096];
  const core::Nanos end = core::monotonic_now_ns() + deadline_ns;
  while (out.size() < count && core::monotonic_now_ns() < end) {
    const std::size_t want = std::min(sizeof buf, count - out.size());
    const IoResult r = t.read_some(std::span<std::uint8_t>(buf, want), 20 * core::kNsPerMs);
    if (last) *last = r.status;
    if (r.status == IoStatus::ok) out.insert(out.end(), buf, buf + r.bytes);
    else if (r.status != IoStatus::timeout) break;
  }
  return out;
}

}  // namespace graspd::drivers::transport::testing
