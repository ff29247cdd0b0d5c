// Walking a clip for replay, carrying on past bad chunks (see clip_replay_walk.hpp).
#include "recorder/clip_replay_walk.hpp"

#include <cstring>

#include "recorder/crc32c.hpp"

namespace graspd::recorder {
namespace {

struct Parsed {
  ChunkType type = ChunkType::header;
  std::span<const std::uint8_t> payload;
  std::uint64_t end = 0;
};

// The chunk at `pos` when its length, type and CRC all check; otherwise the reason it does not.
std::optional<Parsed> parse_at(std::span<const std::uint8_t> file, std::uint64_t pos, std::string* why) {
  auto fail = [&](const char* reason) -> std::optional<Parsed> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (file.size() - pos < kChunkOverhead) return fail("truncated chunk prefix");
  const std::uint32_t len = load_u32_le(file.data() + pos);
  if (len > kMaxChunkPayload) return fail("length over the 16 MiB cap");
  if (file.size() - pos - kChunkOverhead < len) return fail("chunk runs past the end of the file");
  const std::uint8_t type = file[pos + 4];
  if (!is_known_chunk_type(type)) return fail("unknown chunk type");
  const auto payload = file.subspan(pos + 5, len);
  const std::uint32_t crc = crc32c_update(crc32c(file.subspan(pos + 4, 1)), payload);
  if (crc != load_u32_le(file.data() + pos + 5 + len)) return fail("CRC32C mismatch");
  return Parsed{static_cast<ChunkType>(type), payload, pos + kChunkOverhead + len};
}

// Decodes a good chunk into `out`; false when the payload is not its record.
bool take(const Parsed& c, std::uint64_t offset, ClipContents& out) {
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

// The first offset after `from` where a good chunk starts (file size when none does).
std::uint64_t hunt(std::span<const std::uint8_t> file, std::uint64_t from) {
  for (std::uint64_t p = from + 1; p + kChunkOverhead <= file.size(); ++p) {
    if (parse_at(file, p, nullptr)) return p;
  }
  return file.size();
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
    const std::optional<Parsed> c = parse_at(file, pos, &why);
    if (c && take(*c, pos, out)) {
      pos = c->end;
      continue;
    }
    if (c) why = std::string("payload does not decode as a ") + std::string(chunk_type_name(c->type)) + " record";
    const std::uint64_t next = hunt(file, pos);
    out.skipped.push_back({BadChunk{pos, why}, next});
    pos = next;
  }
  return out;
}

}  // namespace graspd::recorder
