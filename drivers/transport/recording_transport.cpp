// RecordingTransport: a ByteTransport decorator that logs both directions into a CaptureWriter.
#include "drivers/transport/capture_writer.hpp"

namespace graspd::drivers::transport {

RecordingTransport::RecordingTransport(ByteTransport& inner, CaptureWriter& writer)
    : inner_(&inner), writer_(&writer) {}

RecordingTransport::RecordingTransport(std::unique_ptr<ByteTransport> inner, std::unique_ptr<CaptureWriter> writer)
    : owned_inner_(std::move(inner)), owned_writer_(std::move(writer)),
      inner_(owned_inner_.get()), writer_(owned_writer_.get()) {}

void RecordingTransport::note(const core::Status& s) {
  if (!s && log_status_) log_status_ = s;
}

IoResult RecordingTransport::read_some(std::span<std::uint8_t> into, core::Nanos timeout_ns) {
  IoResult r = inner_->read_some(into, timeout_ns);
  if (r.status == IoStatus::ok && r.bytes > 0) {
    note(writer_->append_at(Direction::from_device, into.first(r.bytes), r.host_ns));
  }
  return r;
}

IoResult RecordingTransport::write_all(std::span<const std::uint8_t> bytes) {
  IoResult r = inner_->write_all(bytes);
  if (r.bytes > 0) note(writer_->append(Direction::to_device, bytes.first(r.bytes)));
  return r;
}

}  // namespace graspd::drivers::transport
