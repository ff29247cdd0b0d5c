// Clip container encoding and the bounds-checked chunk walker.
#include "recorder/clip_format.hpp"

#include <cstring>

#include <fmt/format.h>

#include "recorder/crc32c.hpp"

namespace graspd::recorder {
namespace {

std::uint32_t chunk_crc(std::uint8_t type, std::span<const std::uint8_t> payload) {
  const std::uint8_t t[1] = {type};
  return crc32c_update(crc32c(t), payload);
}


// Whether a chunk could start at `pos` by its length and type alone (no CRC).
bool plausible_at(std::span<const std::uint8_t> file, std::uint64_t pos) {
  if (pos > file.size() || file.size() - pos < kChunkOverhead) return false;
  const std::uint32_t length = load_u32_le(file.data() + pos);
  return length <= kMaxChunkPayload && std::uint64_t{length} + kChunkOverhead <= file.size() - pos &&
         is_known_chunk_type(file[pos + 4]);
}

}  // namespace

std::uint32_t load_u32_le(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

std::uint64_t load_u64_le(const std::uint8_t* p) {
  return static_cast<std::uint64_t>(load_u32_le(p)) | (static_cast<std::uint64_t>(load_u32_le(p + 4)) << 32);
}

void store_u32_le(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

void store_u64_le(std::vector<std::uint8_t>& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

std::string_view chunk_type_name(ChunkType type) {
  switch (type) {
    case ChunkType::header: return "header";
    case ChunkType::raw: return "raw";
    case ChunkType::frame: return "frame";
    case ChunkType::event: return "event";
    case ChunkType::footer: return "footer";
  }
  return "unknown";
}

bool is_known_chunk_type(std::uint8_t type) { return type >= 1 && type <= 5; }

void append_preamble(std::vector<std::uint8_t>& out) {
  out.insert(out.end(), kClipMagic.begin(), kClipMagic.end());
  store_u32_le(out, kContainerVersion);
  store_u32_le(out, 0);
}

void append_chunk(std::vector<std::uint8_t>& out, ChunkType type, std::span<const std::uint8_t> payload) {
  const auto t = static_cast<std::uint8_t>(type);
  store_u32_le(out, static_cast<std::uint32_t>(payload.size()));
  out.push_back(t);
  out.insert(out.end(), payload.begin(), payload.end());
  store_u32_le(out, chunk_crc(t, payload));
}

void append_trailer(std::vector<std::uint8_t>& out, std::uint64_t footer_offset) {
  store_u64_le(out, footer_offset);
  out.insert(out.end(), kTrailerMagic.begin(), kTrailerMagic.end());
}

ChunkReader::ChunkReader(std::span<const std::uint8_t> file) : file_(file) {
  if (file_.size() < kPreambleSize) {
    stop(ScanEnd::bad, fmt::format("file is {} bytes, shorter than the {}-byte clip preamble", file_.size(),
                                   kPreambleSize));
    return;
  }
  if (std::memcmp(file_.data(), kClipMagic.data(), kClipMagic.size()) != 0) {
    stop(ScanEnd::bad, "not a graspd clip: the file does not start with \"GRASPCLP\"");
    return;
  }
  version_ = load_u32_le(file_.data() + 8);
  if (version_ != kContainerVersion) {
    stop(ScanEnd::bad, fmt::format("clip container version {} is not supported (this reader knows {})", version_,
                                   kContainerVersion));
    return;
  }
  if (const std::uint32_t flags = load_u32_le(file_.data() + 12); flags != 0) {
    stop(ScanEnd::bad, fmt::format("clip preamble flags 0x{:08x} are unknown (this reader knows 0)", flags));
    return;
  }
  pos_ = kPreambleSize;
}

std::optional<ChunkView> ChunkReader::stop(ScanEnd end, std::string reason) {
  end_ = end;
  if (end == ScanEnd::bad) bad_ = BadChunk{pos_, std::move(reason)};
  return std::nullopt;
}

std::string trailer_problem(std::span<const std::uint8_t> file, std::uint64_t footer_end, std::uint64_t footer_offset) {
  const std::uint64_t left = footer_end <= file.size() ? file.size() - footer_end : 0;
  if (left < kTrailerSize) {
    return fmt::format("after the footer: {} bytes where the {}-byte trailer should end the file", left, kTrailerSize);
  }
  const std::uint8_t* p = file.data() + footer_end;
  if (std::memcmp(p + 8, kTrailerMagic.data(), kTrailerMagic.size()) != 0) {
    return "trailer magic \"GCLPTAIL\" missing after the footer";
  }
  if (load_u64_le(p) != footer_offset) {
    return fmt::format("trailer points at offset {}, the footer is at {}", load_u64_le(p), footer_offset);
  }
  return {};
}

std::optional<ChunkView> ChunkReader::check_trailer(std::uint64_t footer_offset) {
  if (std::string why = trailer_problem(file_, pos_, footer_offset); !why.empty()) {
    return stop(ScanEnd::bad, std::move(why));
  }
  pos_ += kTrailerSize;
  if (pos_ < file_.size()) {
    return stop(ScanEnd::bad, fmt::format("{} bytes after the trailer", file_.size() - pos_));
  }
  return stop(ScanEnd::footer);
}

std::optional<ChunkView> ChunkReader::next() {
  if (end_ != ScanEnd::running) return std::nullopt;
  if (after_footer_) return check_trailer(footer_offset_);
  const std::uint64_t left = file_.size() - pos_;
  if (left == 0) return stop(ScanEnd::end_of_data);
  if (left < kChunkOverhead) {
    return stop(ScanEnd::bad, fmt::format("truncated chunk: {} bytes left, a chunk needs at least {}", left,
                                          kChunkOverhead));
  }
  const std::uint8_t* p = file_.data() + pos_;
  const std::uint32_t length = load_u32_le(p);
  const std::uint8_t type = p[4];
  if (length > kMaxChunkPayload) {
    return stop(ScanEnd::bad, fmt::format("chunk length {} exceeds the {}-byte cap", length, kMaxChunkPayload));
  }
  if (static_cast<std::uint64_t>(length) + kChunkOverhead > left) {
    return stop(ScanEnd::bad, fmt::format("truncated chunk: needs {} bytes, {} left in the file",
                                          std::uint64_t{length} + kChunkOverhead, left));
  }
  if (!is_known_chunk_type(type)) return stop(ScanEnd::bad, fmt::format("unknown chunk type {}", type));
  const std::span<const std::uint8_t> payload(p + 5, length);
  const std::uint32_t stored = load_u32_le(p + 5 + length);
  const std::uint32_t computed = chunk_crc(type, payload);
  if (stored != computed) {
    return stop(ScanEnd::bad, fmt::format("CRC32C mismatch in {} chunk: stored 0x{:08x}, computed 0x{:08x}",
                                          chunk_type_name(static_cast<ChunkType>(type)), stored, computed));
  }
  ChunkView view{pos_, static_cast<ChunkType>(type), payload};
  pos_ = view.end();
  if (view.type == ChunkType::footer) {
    after_footer_ = true;
    footer_offset_ = view.offset;
  }
  return view;
}

std::optional<ChunkView> chunk_at(std::span<const std::uint8_t> file, std::uint64_t pos, std::string* why) {
  const auto fail = [&](std::string reason) -> std::optional<ChunkView> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  if (pos > file.size()) return fail(fmt::format("offset {} is past the end of the {}-byte file", pos, file.size()));
  const std::uint64_t left = file.size() - pos;
  if (left < kChunkOverhead) {
    return fail(fmt::format("truncated chunk: {} bytes left, a chunk needs at least {}", left, kChunkOverhead));
  }
  const std::uint8_t* p = file.data() + pos;
  const std::uint32_t length = load_u32_le(p);
  if (length > kMaxChunkPayload) {
    return fail(fmt::format("chunk length {} exceeds the {}-byte cap", length, kMaxChunkPayload));
  }
  if (std::uint64_t{length} + kChunkOverhead > left) {
    return fail(fmt::format("truncated chunk: needs {} bytes, {} left in the file",
                            std::uint64_t{length} + kChunkOverhead, left));
  }
  if (!is_known_chunk_type(p[4])) return fail(fmt::format("unknown chunk type {}", p[4]));
  const std::span<const std::uint8_t> payload(p + 5, length);
  const std::uint32_t stored = load_u32_le(p + 5 + length);
  const std::uint32_t computed = crc32c_update(crc32c(file.subspan(pos + 4, 1)), payload);
  if (stored != computed) {
    return fail(fmt::format("CRC32C mismatch in {} chunk: stored 0x{:08x}, computed 0x{:08x}",
                            chunk_type_name(static_cast<ChunkType>(p[4])), stored, computed));
  }
  return ChunkView{pos, static_cast<ChunkType>(p[4]), payload};
}

std::uint64_t next_good_chunk(std::span<const std::uint8_t> file, std::uint64_t from) {
  for (std::uint64_t p = from + 1; p + kChunkOverhead <= file.size(); ++p) {
    if (!plausible_at(file, p)) continue;
    const std::uint64_t next = p + kChunkOverhead + load_u32_le(file.data() + p);
    const bool followed = next == file.size() || file.size() - next == kTrailerSize || plausible_at(file, next);
    if (followed && chunk_at(file, p, nullptr)) return p;
  }
  return file.size();
}

std::optional<ChunkView> find_footer(std::span<const std::uint8_t> file) {
  if (file.size() < kPreambleSize + kChunkOverhead + kTrailerSize) return std::nullopt;
  const std::uint8_t* t = file.data() + file.size() - kTrailerSize;
  if (std::memcmp(t + 8, kTrailerMagic.data(), kTrailerMagic.size()) != 0) return std::nullopt;
  const std::uint64_t offset = load_u64_le(t);
  const std::uint64_t limit = file.size() - kTrailerSize;
  if (offset < kPreambleSize || offset > limit - kChunkOverhead) return std::nullopt;
  const std::uint8_t* p = file.data() + offset;
  const std::uint32_t length = load_u32_le(p);
  if (offset + kChunkOverhead + length != limit || p[4] != static_cast<std::uint8_t>(ChunkType::footer)) {
    return std::nullopt;
  }
  const std::span<const std::uint8_t> payload(p + 5, length);
  if (load_u32_le(p + 5 + length) != chunk_crc(p[4], payload)) return std::nullopt;
  return ChunkView{offset, ChunkType::footer, payload};
}

}  // namespace graspd::recorder
