// Test helpers: decode a whole byte string into owned events (reply values copied out of the decoder).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "drivers/cyberglove/codec.hpp"

namespace graspd::drivers::cyberglove::testing {

struct OwnedEvent {
  EventKind kind = EventKind::none;
  Record record;
  ReplyKind reply_kind = ReplyKind::echo;
  std::uint8_t letter = 0;
  std::vector<std::uint8_t> value;
  std::uint64_t offset = 0;
};

// Feeds `bytes` in pieces of `chunk` bytes (0 = all at once), then finish().
inline std::vector<OwnedEvent> decode_all(Decoder& dec, std::span<const std::uint8_t> bytes, std::size_t chunk = 0) {
  std::vector<OwnedEvent> events;
  Event ev;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    const std::size_t n = chunk == 0 ? bytes.size() - pos : std::min(chunk, bytes.size() - pos);
    auto piece = bytes.subspan(pos, n);
    pos += n;
    while (true) {
      const std::size_t used = dec.next(piece, ev);
      piece = piece.subspan(used);
      if (ev.kind == EventKind::none) break;
      OwnedEvent o;
      o.kind = ev.kind;
      if (ev.kind == EventKind::record) {
        o.record = ev.record;
        o.offset = ev.record.offset;
      } else {
        o.reply_kind = ev.reply.kind;
        o.letter = ev.reply.letter;
        o.value.assign(ev.reply.value.begin(), ev.reply.value.end());
        o.offset = ev.reply.offset;
      }
      events.push_back(std::move(o));
    }
  }
  dec.finish();
  return events;
}

inline std::vector<OwnedEvent> records_only(const std::vector<OwnedEvent>& all) {
  std::vector<OwnedEvent> out;
  for (const auto& e : all) {
    if (e.kind == EventKind::record) out.push_back(e);
  }
  return out;
}

}  // namespace graspd::drivers::cyberglove::testing
