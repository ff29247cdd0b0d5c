// Tap decorators: pass every call through and hand the moved bytes (or CAN frames) to a callback.
#include "drivers/transport/tap.hpp"

#include <algorithm>
#include <utility>

namespace graspd::drivers::transport {

namespace {

TapChunk frame_chunk(Direction dir, const CanFrame& f, core::Nanos host_ns) {
  TapChunk c;
  c.direction = dir;
  c.bytes = std::span<const std::uint8_t>(f.data.data(), std::min<std::size_t>(f.dlc, f.data.size()));
  c.host_ns = host_ns;
  c.is_can = true;
  c.can_id = f.id;
  c.can_extended = f.extended;
  return c;
}

}  // namespace

TapByteTransport::TapByteTransport(std::unique_ptr<ByteTransport> inner, TapCallback callback,
                                   const core::Clock& clock)
    : inner_(std::move(inner)), callback_(std::move(callback)), clock_(clock) {}

IoResult TapByteTransport::read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) {
  IoResult r = inner_->read_some(into, timeout_ns);
  if (callback_ && r.status == IoStatus::ok && r.bytes > 0) {
    TapChunk c;
    c.direction = Direction::from_device;
    c.bytes = into.first(std::min(r.bytes, into.size()));
    c.host_ns = r.host_ns;
    callback_(c);
  }
  return r;
}

IoResult TapByteTransport::write_all(std::span<const std::uint8_t> bytes) {
  IoResult r = inner_->write_all(bytes);
  if (callback_ && r.bytes > 0) {
    TapChunk c;
    c.direction = Direction::to_device;
    c.bytes = bytes.first(std::min(r.bytes, bytes.size()));
    c.host_ns = clock_.now_ns();
    callback_(c);
  }
  return r;
}

TapCanTransport::TapCanTransport(std::unique_ptr<CanTransport> inner, TapCallback callback, const core::Clock& clock)
    : inner_(std::move(inner)), callback_(std::move(callback)), clock_(clock) {}

IoResult TapCanTransport::read_frame(CanFrame& out, core::Nanos timeout_ns) {
  IoResult r = inner_->read_frame(out, timeout_ns);
  if (callback_ && r.status == IoStatus::ok) callback_(frame_chunk(Direction::from_device, out, out.host_ns));
  return r;
}

IoResult TapCanTransport::write_frame(const CanFrame& frame) {
  IoResult r = inner_->write_frame(frame);
  if (callback_ && r.status == IoStatus::ok) callback_(frame_chunk(Direction::to_device, frame, clock_.now_ns()));
  return r;
}

}  // namespace graspd::drivers::transport
