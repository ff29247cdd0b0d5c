// Walking a clip for replay, carrying on past bad chunks (see clip_replay_walk.hpp).
#include "recorder/clip_replay_walk.hpp"

#include <cstring>

namespace graspd::recorder {
namespace {

// Decodes a good chunk into `out`; false when the payload is not its record.
bool take(const ChunkView& c, std::uint64_t offset, ClipContents& out) {
  const void* p = c.payload.data();
  const int n = static_cast<int>(c.payload.size());
  switch (c.type) {
    case ChunkType::header: {
      v1::ClipHeader h;
      if (!h.ParseFromArray(p, n)) return false;
      if (!out.header) out.header = std::move(h);
      return true;
    }
    case ChunkType::raw: {
      OffsetRaw r;
      r.offset = offset;
      if (!r.raw.ParseFromArray(p, n)) return false;
      out.raw.push_back(std::move(r));
      return true;
    }
    case ChunkType::frame: {
      v1::ClipFrame f;
      if (!f.ParseFromArray(p, n)) return false;
      out.frames.push_back(std::move(f));
      return true;
    }
    case ChunkType::event: {
      v1::TrialEvent e;
      if (!e.ParseFromArray(p, n)) return false;
      out.events.push_back(std::move(e));
      return true;
    }
    case ChunkType::footer: {
      v1::ClipFooter f;
      if (!f.ParseFromArray(p, n)) return false;
      out.footer = true;
      return true;
    }
  }
  return false;
}

}  // namespace

ClipContents walk_clip(std::span<const std::uint8_t> file) {
  ClipContents out;
  if (file.size() < kPreambleSize || std::memcmp(file.data(), kClipMagic.data(), kClipMagic.size()) != 0) {
    out.not_a_clip = "no GRASPCLP preamble at offset 0";
    return out;
  }
  std::uint64_t pos = kPreambleSize;
  while (pos < file.size() && !out.footer) {
    std::string why;
    const std::optional<ChunkView> c = chunk_at(file, pos, &why);
    if (c && take(*c, pos, out)) {
      pos = c->end();
      continue;
    }
    if (c) why = std::string("payload does not decode as a ") + std::string(chunk_type_name(c->type)) + " record";
    const std::uint64_t next = next_good_chunk(file, pos);
    out.skipped.push_back({BadChunk{pos, why}, next});
    pos = next;
  }
  return out;
}

}  // namespace graspd::recorder
