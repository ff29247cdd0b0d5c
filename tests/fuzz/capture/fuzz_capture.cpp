// libFuzzer target for the capture text format (drivers/transport/capture.hpp). The input is the file's text.
// Invariants (checked with __builtin_trap): a capture that parses formats to text that parses back to the same
// header and chunks (times truncated to the microseconds the format writes), and formatting is then stable.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "drivers/transport/capture.hpp"

namespace tr = graspd::drivers::transport;

namespace {

void require(bool ok) {
  if (!ok) __builtin_trap();
}

std::string format_all(const tr::Capture& cap) {
  std::string out = tr::format_capture_header(cap.header);
  for (const tr::CaptureChunk& c : cap.chunks) out += tr::format_capture_chunk(c);
  return out;
}

bool same_chunk(const tr::CaptureChunk& a, const tr::CaptureChunk& b, graspd::core::Nanos a_step_ns) {
  return a.t_ns / a_step_ns * a_step_ns == b.t_ns && a.dir == b.dir && a.bytes == b.bytes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  (void)tr::looks_like_capture({data, size});
  const auto first = tr::parse_capture(text);
  if (!first) {
    require(!first.error().message.empty());
    return 0;
  }
  for (const tr::CaptureChunk& c : first->chunks) {
    require(!c.bytes.empty() && c.t_ns >= 0 && c.line >= 2);
    (void)tr::to_hex(c.bytes);
  }
  require(first->device_bytes().size() <= size);

  const std::string text1 = format_all(*first);
  const auto second = tr::parse_capture(text1);
  require(second.ok());
  require(second->header.version == first->header.version && second->header.keys == first->header.keys);
  require(second->chunks.size() == first->chunks.size());
  for (std::size_t i = 0; i < first->chunks.size(); ++i) {
    require(same_chunk(first->chunks[i], second->chunks[i], 1000));
  }
  require(second->device_bytes() == first->device_bytes());
  require(format_all(*second) == text1);
  return 0;
}
