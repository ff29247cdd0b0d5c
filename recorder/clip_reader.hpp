// Reading a clip as recorder/CLIP_FORMAT.md "Reading a clip" specifies: every chunk checked (container CRCs, then
// each payload decoded as its graspd.v1 record, the header first, the footer's counts against what the file
// holds). A bad chunk after the header does not end the walk: the reader resynchronises at the next offset where
// a whole chunk checks (length, type, CRC32C) and reports each skipped range. Never throws, never reads out of
// bounds.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "graspd/v1/clip.pb.h"
#include "recorder/clip_format.hpp"

namespace graspd::recorder {

inline constexpr std::uint64_t kFrameIndexStride = 256;  // the writer's default; the reader rebuilds with it

// The start-up copies (RawChunk.startup) of one device a clip holds.
struct StartupSeen {
  std::uint64_t chunks_to = 0, chunks_from = 0;  // host→device, device→host
  std::uint64_t bytes_to = 0, bytes_from = 0;
  std::int64_t first_ns = 0, last_ns = 0;        // their original host times
  std::uint64_t chunks() const { return chunks_to + chunks_from; }
};

// Bytes the reader skipped: from a bad chunk (or bad trailer) to the next good chunk (or the end of the file).
struct SkippedRange {
  std::uint64_t offset = 0;  // where the bad chunk starts
  std::uint64_t length = 0;  // bytes skipped from there
  std::string reason;        // why the chunk at `offset` is bad
  std::uint64_t frames_before = 0;  // good frames read before this range
};

struct ClipScan {
  std::uint64_t file_size = 0;
  std::uint32_t container_version = 0;
  std::optional<v1::ClipHeader> header;
  // Set when a footer followed by its trailer closed the clip. After skipped ranges it is the writer's footer as
  // found (its counts, which cannot agree with a damaged file, are not checked); `index` is what the file holds.
  std::optional<v1::ClipFooter> footer;
  std::uint64_t clip_end = 0;            // with a footer: just past its trailer (bytes after it are a skipped range)
  v1::ClipFooter index;                  // rebuilt from the good chunks before the footer (status unset)
  std::vector<v1::TrialEvent> events;
  std::int64_t first_frame_ns = 0, last_frame_ns = 0;
  std::array<StartupSeen, 3> startup{};  // indexed by ClipDevice
  std::uint64_t good_end = 0;            // just past the last good chunk before the footer
  ScanEnd end = ScanEnd::running;
  std::optional<BadChunk> first_bad;     // the first bad chunk (= skipped.front() when there is a header)
  std::vector<SkippedRange> skipped;     // every bad range after the header, in file order
  // True when the only damage is bytes after the footer's trailer: the clip up to clip_end is whole.
  bool only_trailing_bytes() const { return footer && skipped.size() == 1 && skipped.front().offset == clip_end; }

  std::uint64_t skipped_bytes() const;
  // Good frames after the first skipped range (0 when nothing was skipped).
  std::uint64_t frames_after_damage() const;

  bool complete() const { return footer.has_value() && !first_bad; }
};

struct ScanVisitors {
  std::function<void(const v1::ClipFrame&, std::uint64_t offset)> on_frame;
  std::function<void(const v1::RawChunk&, std::uint64_t offset)> on_raw;
};

ClipScan scan_clip(std::span<const std::uint8_t> file, const ScanVisitors& visitors = {});

std::string_view status_name(v1::ClipStatus status);  // complete | incomplete | failed | unspecified
std::string_view device_name(v1::ClipDevice device);  // cyberglove | gypsy | unspecified
std::string_view event_kind_name(v1::TrialEventKind kind);

// One word for `clip list`: complete | incomplete | failed (from the footer), unfinished (no footer, every
// chunk good: recover it), damaged (a bad chunk: verify names it), not-a-clip.
std::string clip_state(const ClipScan& scan);

// What a damaged clip lost, for warnings: "bad chunk at offset O (REASON), N bytes skipped; ...; F frames read: B
// before the first bad chunk, A after" (a clip without a header: "no clip header: offset O: REASON"). "" when
// undamaged.
std::string damage_text(const ClipScan& scan);

// "skipped N bytes at offset O (REASON); ..." for each range ("" when none): what recovery dropped.
std::string skipped_text(const std::vector<SkippedRange>& skipped);

}  // namespace graspd::recorder
