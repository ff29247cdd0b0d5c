// libFuzzer entry for the CyberGlove decoder. Byte 0 picks the record format (sensors, timestamp, status, hires),
// byte 1 the piece size; then pieces are fed, each possibly preceded by an expectation switch. Invariants: every
// byte is either in an accepted frame or counted as discarded; decoded sensor values are never 0 (8-bit) and fit
// 12 bits (hires); event offsets increase; the counters agree with the events.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "drivers/cyberglove/codec.hpp"

namespace cg = graspd::drivers::cyberglove;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

std::size_t frame_bytes(const cg::Event& ev, const cg::RecordFormat& f) {
  if (ev.kind == cg::EventKind::record) return f.record_bytes() + (ev.record.error != 0 ? 2 : 0);
  switch (ev.reply.kind) {
    case cg::ReplyKind::echo: case cg::ReplyKind::stop: return 2;
    case cg::ReplyKind::error: return 3;
    case cg::ReplyKind::restart: case cg::ReplyKind::hires_ack: return 4;
    case cg::ReplyKind::query: case cg::ReplyKind::info: return ev.reply.value.size() + 3;
  }
  return 0;
}

constexpr std::uint8_t kCommands[] = {0, '?', 'T', 'U', 'D', 'F', 'M', 'N', 'L', cg::kCtrlC, cg::kCtrlR,
                                      cg::kHiresPrefix, 'G'};
constexpr std::uint8_t kLetters[] = {'G', 'S', 'N', 'R', 'T', 'K', 'M', 'P', 'i', 'e', 'u', 'Z'};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  cg::RecordFormat f;
  f.sensors = 1 + data[0] % 24;
  f.timestamp = (data[0] & 0x20) != 0;
  f.status = (data[0] & 0x40) != 0;
  f.hires = (data[0] & 0x80) != 0 && (data[0] & 0x18) == 0x18;
  if (f.hires) f.sensors = 22;
  const std::size_t piece = 1 + data[1] % 64;
  cg::Decoder dec(f);
  std::span<const std::uint8_t> in(data + 2, size - 2);
  std::uint64_t accepted = 0, records = 0, fed = 0;
  std::int64_t last_offset = -1;
  cg::Event ev;
  while (!in.empty()) {
    std::span<const std::uint8_t> chunk = in.first(std::min(piece, in.size()));
    in = in.subspan(chunk.size());
    fed += chunk.size();
    if (chunk[0] >= 0xF0) {  // switch what the decoder waits for (driven by the data, bytes still fed)
      const std::uint8_t c = kCommands[chunk[0] % sizeof kCommands];
      if (c == 0) {
        dec.expect_records();
      } else {
        dec.expect_reply(c, kLetters[(chunk.size() > 1 ? chunk[1] : 0) % sizeof kLetters]);
      }
    }
    while (true) {
      chunk = chunk.subspan(dec.next(chunk, ev));
      if (ev.kind == cg::EventKind::none) break;
      const std::uint64_t off = ev.kind == cg::EventKind::record ? ev.record.offset : ev.reply.offset;
      require(static_cast<std::int64_t>(off) > last_offset);
      last_offset = static_cast<std::int64_t>(off);
      accepted += frame_bytes(ev, dec.format());
      if (ev.kind == cg::EventKind::record) {
        ++records;
        require(ev.record.count == dec.format().sensors);
        for (auto v : ev.record.values()) require(f.hires ? v <= 0x0FFF : v != 0);
      }
    }
  }
  dec.finish();
  const auto& c = dec.counters();
  require(c.bytes == fed);
  require(c.records == records);
  require(accepted + c.discarded_bytes == fed);
  require(c.bad_records <= c.discarded_bytes && c.resyncs <= c.discarded_bytes);
  return 0;
}
