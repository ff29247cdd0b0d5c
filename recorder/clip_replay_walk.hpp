// The clip walk that replay needs: every readable chunk of a clip, in file order, carrying on past a bad chunk
// (gpsd's lexer idea applied to the container: hunt forward for the next chunk whose length, type and CRC32C all
// check, and say where the hunt started and ended). `scan_clip` stops at the first bad chunk; replay must not.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "graspd/v1/clip.pb.h"
#include "recorder/clip_format.hpp"

namespace graspd::recorder {

struct SkippedChunk {
  BadChunk bad;                  // where the bad chunk starts and why it is bad
  std::uint64_t resumed_at = 0;  // offset of the next good chunk (the file size when none followed)
};

struct OffsetRaw {
  v1::RawChunk raw;
  std::uint64_t offset = 0;  // of the chunk's length prefix
};

struct ClipContents {
  std::optional<v1::ClipHeader> header;
  std::vector<OffsetRaw> raw;            // file order
  std::vector<v1::ClipFrame> frames;     // file order
  std::vector<v1::TrialEvent> events;
  std::vector<SkippedChunk> skipped;     // every bad stretch, in file order
  bool footer = false;                   // a footer chunk was reached
  std::string not_a_clip;                // set when the preamble is wrong (nothing else is read)
};

// Never throws, never reads out of bounds. A chunk that fails (length, type, CRC, or a payload that does not
// decode as its record) is reported by offset and the walk hunts forward for the next good chunk. Stops at the
// footer chunk (the trailer follows it).
ClipContents walk_clip(std::span<const std::uint8_t> file);

}  // namespace graspd::recorder
