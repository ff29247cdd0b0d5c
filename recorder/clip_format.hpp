// The clip container (CLIP_FORMAT.md): preamble, CRC32C-checked length-prefixed chunks, footer and trailer.
// Pure encoding and decoding over byte buffers; no I/O. The chunk walker never trusts a length, never reads past
// the buffer, and stops at the first bad chunk, reporting its offset and why (scan_clip reads on past it).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace graspd::recorder {

inline constexpr std::string_view kClipMagic = "GRASPCLP";   // 8 bytes at offset 0
inline constexpr std::string_view kTrailerMagic = "GCLPTAIL";  // last 8 bytes of a final clip
inline constexpr std::uint32_t kContainerVersion = 1;
inline constexpr std::size_t kPreambleSize = 16;     // magic, u32 version, u32 flags (0)
inline constexpr std::size_t kChunkOverhead = 9;     // u32 length, u8 type, u32 CRC32C
inline constexpr std::size_t kTrailerSize = 16;      // u64 footer offset, magic
inline constexpr std::uint32_t kMaxChunkPayload = 16u << 20;  // a longer length prefix is corruption

enum class ChunkType : std::uint8_t { header = 1, raw = 2, frame = 3, event = 4, footer = 5 };

std::string_view chunk_type_name(ChunkType type);
bool is_known_chunk_type(std::uint8_t type);

// --- encoding -------------------------------------------------------------------------------------------------
void append_preamble(std::vector<std::uint8_t>& out);
// Appends [u32 LE payload length][u8 type][payload][u32 LE CRC32C(type, payload)].
void append_chunk(std::vector<std::uint8_t>& out, ChunkType type, std::span<const std::uint8_t> payload);
void append_trailer(std::vector<std::uint8_t>& out, std::uint64_t footer_offset);

// --- decoding -------------------------------------------------------------------------------------------------
struct ChunkView {
  std::uint64_t offset = 0;  // of the length prefix, from the start of the file
  ChunkType type = ChunkType::header;
  std::span<const std::uint8_t> payload;
  std::uint64_t end() const { return offset + payload.size() + kChunkOverhead; }
};

struct BadChunk {
  std::uint64_t offset = 0;  // where the bad chunk (or the bad preamble / trailer) starts
  std::string reason;
};

enum class ScanEnd {
  running,      // next() has not returned nullopt yet
  footer,       // a footer chunk and a valid trailer closed the file
  end_of_data,  // the data ended cleanly after a chunk, without a footer (an unfinished clip)
  bad,          // stopped at a bad preamble, chunk or trailer: see bad()
};

// Walks the chunks of a clip held in memory, front to back.
class ChunkReader {
 public:
  explicit ChunkReader(std::span<const std::uint8_t> file);

  // The next good chunk (the footer included), or nullopt when the walk is over; end() then says why.
  std::optional<ChunkView> next();

  ScanEnd end() const { return end_; }
  const std::optional<BadChunk>& bad() const { return bad_; }
  std::uint64_t good_end() const { return pos_; }  // just past the last good chunk (or the preamble)
  std::uint32_t version() const { return version_; }

 private:
  std::optional<ChunkView> stop(ScanEnd end, std::string reason = {});
  std::optional<ChunkView> check_trailer(std::uint64_t footer_offset);

  std::span<const std::uint8_t> file_;
  std::uint64_t pos_ = 0;
  std::uint32_t version_ = 0;
  bool after_footer_ = false;
  std::uint64_t footer_offset_ = 0;
  ScanEnd end_ = ScanEnd::running;
  std::optional<BadChunk> bad_;
};

// The chunk at `pos` when its length, type and CRC32C check; otherwise nullopt and, with `why`, the reason
// ("CRC32C mismatch in frame chunk: stored 0x..., computed 0x...", "truncated chunk: ...").
std::optional<ChunkView> chunk_at(std::span<const std::uint8_t> file, std::uint64_t pos, std::string* why = nullptr);

// Resynchronisation past damage: the first offset after `from` where a whole chunk checks (the file's size when
// none does). A candidate's CRC is computed only when what follows it is the end of the file, a trailer's room or
// another plausible chunk (length and type): in garbage a length and type that pass by chance are common enough
// that a CRC over each (up to 16 MiB) would make the search quadratic.
std::uint64_t next_good_chunk(std::span<const std::uint8_t> file, std::uint64_t from);

// Why the bytes from `footer_end` on do not begin with the trailer of the footer chunk at `footer_offset`: fewer
// than 16 bytes, no "GCLPTAIL", or an offset that is not the footer's (checked in that order); "" when they do.
// Bytes after a good trailer are not this check's concern (the reader reports them as a range of their own).
std::string trailer_problem(std::span<const std::uint8_t> file, std::uint64_t footer_end, std::uint64_t footer_offset);

// The footer chunk found through the trailer, without walking the file; nullopt when there is no valid one.
std::optional<ChunkView> find_footer(std::span<const std::uint8_t> file);

// Little-endian helpers shared by the reader and the tests.
std::uint32_t load_u32_le(const std::uint8_t* p);
std::uint64_t load_u64_le(const std::uint8_t* p);
void store_u32_le(std::vector<std::uint8_t>& out, std::uint32_t v);
void store_u64_le(std::vector<std::uint8_t>& out, std::uint64_t v);

}  // namespace graspd::recorder
