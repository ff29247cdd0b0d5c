// Recovery of unfinished or damaged clips: every good chunk kept (skipped ranges left out), then a new footer.
#include "recorder/clip_recover.hpp"

#include <sys/stat.h>

#include <fmt/format.h>

namespace graspd::recorder {
namespace {

std::span<const std::uint8_t> as_bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

bool ends_with(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The input without its skipped ranges, up to its last good chunk before the footer: the preamble and every good
// chunk, byte for byte.
std::vector<std::uint8_t> good_chunks(std::span<const std::uint8_t> file, const ClipScan& scan) {
  std::vector<std::uint8_t> out;
  std::uint64_t pos = 0;
  for (const SkippedRange& r : scan.skipped) {
    if (r.offset >= scan.good_end) break;
    out.insert(out.end(), file.begin() + static_cast<std::ptrdiff_t>(pos),
               file.begin() + static_cast<std::ptrdiff_t>(r.offset));
    pos = r.offset + r.length;
  }
  if (pos < scan.good_end) {
    out.insert(out.end(), file.begin() + static_cast<std::ptrdiff_t>(pos),
               file.begin() + static_cast<std::ptrdiff_t>(scan.good_end));
  }
  return out;
}

std::string recovery_text(const Recovery& r, const ClipScan& scan) {
  std::string why = skipped_text(scan.skipped);
  if (why.empty()) {
    why = scan.first_bad ? fmt::format("cut at offset {} ({})", scan.first_bad->offset, scan.first_bad->reason)
                         : std::string("the recording stopped without a footer");
  }
  return fmt::format("recovered: kept {} bytes ({} frames), dropped {} bytes; {}", r.kept_bytes, r.frames,
                     r.dropped_bytes, why);
}

}  // namespace

core::Result<Recovery> recover_clip_bytes(std::span<const std::uint8_t> file) {
  const ClipScan scan = scan_clip(file);
  if (!scan.header) {
    const std::string why = scan.first_bad ? fmt::format("offset {}: {}", scan.first_bad->offset, scan.first_bad->reason)
                                           : std::string("no header");
    return core::make_error("nothing to recover: the clip has no good header chunk (" + why + ")");
  }
  if (scan.complete()) return core::make_error("nothing to recover: the clip is complete and every chunk is good");

  Recovery r;
  if (scan.only_trailing_bytes()) {
    // The clip itself is whole: it is written as it was, without the bytes after its trailer (its footer and
    // status unchanged, no RECOVERED event: nothing of it was lost).
    r.bytes.assign(file.begin(), file.begin() + static_cast<std::ptrdiff_t>(scan.clip_end));
    r.kept_bytes = r.bytes.size();
    r.dropped_bytes = file.size() - r.kept_bytes;
    r.frames = scan.index.frame_count();
    r.cut_at = scan.first_bad;
    r.skipped = scan.skipped;
    return r;
  }
  r.bytes = good_chunks(file, scan);
  r.kept_bytes = r.bytes.size();
  r.dropped_bytes = file.size() - r.kept_bytes;
  r.frames = scan.index.frame_count();
  r.cut_at = scan.first_bad;
  r.skipped = scan.skipped;
  // The offsets of the kept chunks moved up by what was skipped before them: the index is the kept bytes' own.
  const ClipScan kept = scan_clip(r.bytes);
  const std::string text = recovery_text(r, scan);

  v1::TrialEvent event;
  event.set_kind(v1::TRIAL_EVENT_RECOVERED);
  event.set_host_ns(kept.index.last_ns());
  event.set_text(text);
  std::string payload;
  event.SerializeToString(&payload);

  v1::ClipFooter footer = kept.index;
  footer.add_event_offsets(r.bytes.size());
  append_chunk(r.bytes, ChunkType::event, as_bytes(payload));
  footer.set_chunk_count(footer.chunk_count() + 1);
  footer.set_event_count(footer.event_count() + 1);
  footer.set_payload_bytes(footer.payload_bytes() + payload.size());
  footer.set_status(v1::CLIP_STATUS_INCOMPLETE);
  footer.set_status_text(text);

  const std::uint64_t footer_offset = r.bytes.size();
  footer.SerializeToString(&payload);
  append_chunk(r.bytes, ChunkType::footer, as_bytes(payload));
  append_trailer(r.bytes, footer_offset);
  return r;
}

std::string default_recovered_path(const std::string& input) {
  if (ends_with(input, ".clip.partial")) return input.substr(0, input.size() - 8);
  if (ends_with(input, ".clip")) return input.substr(0, input.size() - 5) + ".recovered.clip";
  return input + ".recovered.clip";
}

core::Result<RecoverFileResult> recover_clip_file(FileSystem& fs, const std::string& input,
                                                  const std::string& output, bool remove_input) {
  auto data = read_whole_file(input);
  if (!data) return data.error();
  auto recovery = recover_clip_bytes(*data);
  if (!recovery) return core::make_error(input + ": " + recovery.error().message);
  struct stat st {};
  if (::stat(output.c_str(), &st) == 0) {
    return core::make_error(fmt::format("{}: the output {} already exists; not overwriting it", input, output));
  }
  const core::Status written = write_file_atomically(fs, output, recovery->bytes);
  if (!written) return core::make_error(input + ": writing the recovered clip: " + written.error().message);
  if (remove_input && output != input) {
    const core::Status removed = fs.remove(input);
    if (!removed) return removed.error();
    const core::Status synced = fs.sync_dir(parent_dir(input));
    if (!synced) return synced.error();
  }
  return RecoverFileResult{std::move(*recovery), output};
}

}  // namespace graspd::recorder
