// Tap decorators: a ByteTransport / CanTransport that hands every chunk read and every chunk written, tagged
// with its direction and host time, to a callback (the daemon's recorder stores both directions of the wire).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "core/time.hpp"
#include "drivers/transport/capture.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::transport {

// One chunk as it crossed the transport. The span is valid only during the callback.
struct TapChunk {
  Direction direction = Direction::from_device;
  std::span<const std::uint8_t> bytes;  // serial: the bytes moved; CAN: the frame's data (dlc bytes)
  core::Nanos host_ns = 0;              // read: arrival (the inner transport's host_ns); write: when it completed
  bool is_can = false;                  // a CAN frame: can_id / can_extended are set
  std::uint32_t can_id = 0;
  bool can_extended = false;
};

using TapCallback = std::function<void(const TapChunk& chunk)>;

// Contract (both decorators):
// - Every call goes to the inner transport unchanged; results are returned unchanged.
// - read: an ok result with bytes (a frame) is handed to the callback, from_device, host_ns = the result's
//   (frame's) host_ns. Timeouts, gone and errors are not.
// - write: the bytes the inner transport reports written (IoResult::bytes, also on a failed write that moved
//   some) are handed to the callback, to_device, host_ns = the clock's time when the write returned.
//   A CAN write is handed over when it returned ok.
// - discard_input() drops bytes that were never read: nothing is handed over.
// - The callback runs on the caller's thread, inside the call; a null callback makes the tap a pass-through.
class TapByteTransport final : public ByteTransport {
 public:
  TapByteTransport(std::unique_ptr<ByteTransport> inner, TapCallback callback,
                   const core::Clock& clock = core::MonotonicClock::instance());

  const std::string& name() const override { return inner_->name(); }
  IoResult read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) override;
  IoResult write_all(std::span<const std::uint8_t> bytes) override;
  void discard_input() override { inner_->discard_input(); }
  int native_handle() const override { return inner_->native_handle(); }

  ByteTransport& inner() { return *inner_; }

 private:
  std::unique_ptr<ByteTransport> inner_;
  TapCallback callback_;
  const core::Clock& clock_;
};

class TapCanTransport final : public CanTransport {
 public:
  TapCanTransport(std::unique_ptr<CanTransport> inner, TapCallback callback,
                  const core::Clock& clock = core::MonotonicClock::instance());

  const std::string& name() const override { return inner_->name(); }
  IoResult read_frame(CanFrame& out, core::Nanos timeout_ns) override;
  IoResult write_frame(const CanFrame& frame) override;

  CanTransport& inner() { return *inner_; }

 private:
  std::unique_ptr<CanTransport> inner_;
  TapCallback callback_;
  const core::Clock& clock_;
};

}  // namespace graspd::drivers::transport
