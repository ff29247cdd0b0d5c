// Recovery: turns a clip without a footer (a crash, a kill -9, a pulled disk) or with bad chunks into a final
// clip holding every good chunk (the reader's skipped ranges left out, every intact chunk after them kept, byte for
// byte), closed by a RECOVERED event and an INCOMPLETE footer. A final clip whose only damage is bytes after its
// trailer is written as it was without them.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/result.hpp"
#include "recorder/clip_reader.hpp"
#include "recorder/file_sink.hpp"

namespace graspd::recorder {

struct Recovery {
  std::vector<std::uint8_t> bytes;     // the final clip
  std::uint64_t kept_bytes = 0;        // of the input: the preamble and every good chunk before its footer
  std::uint64_t dropped_bytes = 0;     // skipped ranges, the old footer and trailer
  std::uint64_t frames = 0;
  std::optional<BadChunk> cut_at;      // the first bad chunk, when there was one
  std::vector<SkippedRange> skipped;   // every range the reader skipped (ClipScan::skipped)
};

// Pure. Fails when the input has no good header (nothing to keep) or is already a complete, valid clip.
core::Result<Recovery> recover_clip_bytes(std::span<const std::uint8_t> file);

// `<name>.clip.partial` → `<name>.clip`; anything else → `<stem>.recovered.clip`.
std::string default_recovered_path(const std::string& input);

struct RecoverFileResult {
  Recovery recovery;
  std::string output_path;
};

// Reads input, writes the recovered clip atomically to output (refusing to overwrite an existing file),
// and removes the input when remove_input is set and the output is durable.
core::Result<RecoverFileResult> recover_clip_file(FileSystem& fs, const std::string& input,
                                                  const std::string& output, bool remove_input);

}  // namespace graspd::recorder
