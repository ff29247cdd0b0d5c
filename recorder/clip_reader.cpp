// scan_clip: the container walk plus record-level checks, rebuilding the index the footer should hold; past a bad
// chunk it resynchronises at the next chunk whose length, type and CRC32C check.
#include "recorder/clip_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace graspd::recorder {
namespace {

class Scanner {
 public:
  Scanner(std::span<const std::uint8_t> file, const ScanVisitors& visitors)
      : file_(file), reader_(file), visitors_(visitors) {
    scan_.file_size = file.size();
    scan_.good_end = reader_.good_end();
    scan_.index.mutable_raw_count_by_device()->Resize(3, 0);
  }

  ClipScan run() {
    while (auto chunk = reader_.next()) {
      if (!accept(*chunk)) break;
    }
    if (scan_.footer) return finish();
    std::optional<BadChunk> bad = pending_ ? pending_ : reader_.bad();
    if (bad && !scan_.header) scan_.first_bad = std::move(bad);
    else if (bad) resync(std::move(*bad));
    return finish();
  }

 private:
  bool reject(std::uint64_t offset, std::string reason) {
    pending_ = BadChunk{offset, std::move(reason)};
    return false;
  }

  void skip(std::uint64_t from, std::uint64_t to, std::string reason) {
    scan_.skipped.push_back(SkippedRange{from, to - from, std::move(reason), scan_.index.frame_count()});
  }

  // From a bad chunk on: skip to the next chunk that checks, read good chunks from there, and again at the next
  // bad one, until a footer with its trailer or the end of the file.
  void resync(BadChunk bad) {
    std::uint64_t pos = bad.offset;
    std::string reason = std::move(bad.reason);
    for (;;) {
      const std::uint64_t next = next_good_chunk(file_, pos);
      skip(pos, next, std::move(reason));
      pos = next;
      for (;;) {
        if (pos >= file_.size()) return;  // the file ends cleanly after a good chunk
        const std::optional<ChunkView> c = chunk_at(file_, pos, &reason);
        if (!c) break;
        if (c->type == ChunkType::footer) {
          if (footer_after_damage(*c, reason)) return;
          // A footer that does not end the file with its trailer (a bad trailer, or more bytes after it, as in two
          // clips joined by `cat`) is skipped with what follows up to the next good chunk: kept, it would end up
          // in the middle of a recovered clip.
          if (reason.empty()) reason = "footer not closing the file: " + trailer_problem(file_, c->end(), c->offset);
          break;
        }
        if (!accept(*c)) {
          reason = std::move(pending_->reason);
          pending_.reset();
          break;
        }
        pos = c->end();
      }
    }
  }

  // A footer after skipped ranges: kept as found (its counts cannot agree), when it parses and its trailer follows
  // it. Otherwise false, with `reason` set when the footer itself is bad ("" when only its trailer is).
  bool footer_after_damage(const ChunkView& c, std::string& reason) {
    v1::ClipFooter f;
    if (!f.ParseFromArray(c.payload.data(), static_cast<int>(c.payload.size()))) {
      reason = fmt::format("footer chunk payload ({} bytes) does not parse as graspd.v1.ClipFooter", c.payload.size());
      return false;
    }
    reason.clear();
    if (!trailer_problem(file_, c.end(), c.offset).empty()) return false;
    keep_footer(c, std::move(f));
    return true;
  }

  // The footer and its trailer end the clip: bytes after the trailer belong to no chunk of it and are reported as
  // one range of their own (the footer and every chunk before it stay as read).
  void keep_footer(const ChunkView& c, v1::ClipFooter f) {
    scan_.footer = std::move(f);
    scan_.clip_end = c.end() + kTrailerSize;
    if (scan_.clip_end < file_.size()) {
      skip(scan_.clip_end, file_.size(), fmt::format("{} bytes after the trailer", file_.size() - scan_.clip_end));
    }
  }

  template <class Message>
  bool parse(const ChunkView& c, Message& m, const char* type_name) {
    if (m.ParseFromArray(c.payload.data(), static_cast<int>(c.payload.size()))) return true;
    return reject(c.offset, fmt::format("{} chunk payload ({} bytes) does not parse as graspd.v1.{}",
                                        chunk_type_name(c.type), c.payload.size(), type_name));
  }

  void note_time(std::int64_t t_ns) {
    auto& ix = scan_.index;
    if (!have_time_) {
      ix.set_first_ns(t_ns);
      ix.set_last_ns(t_ns);
      have_time_ = true;
    }
    ix.set_first_ns(std::min(ix.first_ns(), t_ns));
    ix.set_last_ns(std::max(ix.last_ns(), t_ns));
  }

  void note_startup(const v1::RawChunk& r) {
    const auto d = static_cast<std::size_t>(r.device());
    if (d >= scan_.startup.size()) return;
    StartupSeen& s = scan_.startup[d];
    const bool to = r.direction() == v1::RAW_DIRECTION_TO_DEVICE;
    if (s.chunks() == 0) s.first_ns = s.last_ns = r.host_ns();
    s.first_ns = std::min(s.first_ns, r.host_ns());
    s.last_ns = std::max(s.last_ns, r.host_ns());
    (to ? s.chunks_to : s.chunks_from) += 1;
    (to ? s.bytes_to : s.bytes_from) += r.data().size();
  }

  bool accept(const ChunkView& c) {
    if (!scan_.header && c.type != ChunkType::header) {
      return reject(c.offset, fmt::format("first chunk is a {} chunk; a clip starts with its header",
                                          chunk_type_name(c.type)));
    }
    if (c.type == ChunkType::footer) return accept_footer(c);
    if (!accept_record(c)) return false;
    auto& ix = scan_.index;
    ix.set_chunk_count(ix.chunk_count() + 1);
    ix.set_payload_bytes(ix.payload_bytes() + c.payload.size());
    scan_.good_end = c.end();
    return true;
  }

  bool accept_record(const ChunkView& c) {
    auto& ix = scan_.index;
    switch (c.type) {
      case ChunkType::header: {
        if (scan_.header) return reject(c.offset, "a second header chunk");
        v1::ClipHeader h;
        if (!parse(c, h, "ClipHeader")) return false;
        if (!(std::isfinite(h.object_margin_m()) && h.object_margin_m() >= 0)) {
          return reject(c.offset, fmt::format("header chunk: object_margin_m is {}, not a finite number >= 0",
                                              std::isnan(h.object_margin_m()) ? std::string("nan")
                                                                              : fmt::format("{:g}", h.object_margin_m())));
        }
        ix.set_header_offset(c.offset);
        note_time(h.start_host_ns());
        scan_.header = std::move(h);
        return true;
      }
      case ChunkType::raw: {
        v1::RawChunk r;
        if (!parse(c, r, "RawChunk")) return false;
        ix.set_raw_count(ix.raw_count() + 1);
        const int d = static_cast<int>(r.device());
        if (d >= 0 && d < ix.raw_count_by_device_size()) ix.set_raw_count_by_device(d, ix.raw_count_by_device(d) + 1);
        if (r.startup()) {
          ix.set_startup_count(ix.startup_count() + 1);
          note_startup(r);
        } else {
          note_time(r.host_ns());
        }
        if (visitors_.on_raw) visitors_.on_raw(r, c.offset);
        return true;
      }
      case ChunkType::frame: return accept_frame(c);
      case ChunkType::event: {
        v1::TrialEvent e;
        if (!parse(c, e, "TrialEvent")) return false;
        ix.set_event_count(ix.event_count() + 1);
        ix.add_event_offsets(c.offset);
        note_time(e.host_ns());
        scan_.events.push_back(std::move(e));
        return true;
      }
      case ChunkType::footer: break;
    }
    return false;
  }

  bool accept_frame(const ChunkView& c) {
    auto& ix = scan_.index;
    v1::ClipFrame f;
    if (!parse(c, f, "ClipFrame")) return false;
    if (ix.frame_count() % kFrameIndexStride == 0) {
      auto* e = ix.add_frame_index();
      e->set_t_ns(f.t_ns());
      e->set_offset(c.offset);
    }
    if (ix.frame_count() == 0) scan_.first_frame_ns = f.t_ns();
    scan_.last_frame_ns = f.t_ns();
    ix.set_frame_count(ix.frame_count() + 1);
    note_time(f.t_ns());
    if (visitors_.on_frame) visitors_.on_frame(f, c.offset);
    return true;
  }

  // Every count of the footer is checked against the good chunks before it, in this order; its times, offsets and
  // seek index are the writer's and not checked (the rebuilt index has the reader's own).
  bool accept_footer(const ChunkView& c) {
    v1::ClipFooter f;
    if (!parse(c, f, "ClipFooter")) return false;
    const auto& ix = scan_.index;
    const auto mismatch = [&](const char* what, std::uint64_t said, std::uint64_t found) {
      return reject(c.offset, fmt::format("footer says {} {}, the file holds {}", said, what, found));
    };
    if (f.chunk_count() != ix.chunk_count()) return mismatch("chunks", f.chunk_count(), ix.chunk_count());
    if (f.raw_count() != ix.raw_count()) return mismatch("raw chunks", f.raw_count(), ix.raw_count());
    const std::vector<std::uint64_t> said(f.raw_count_by_device().begin(), f.raw_count_by_device().end());
    const std::vector<std::uint64_t> found(ix.raw_count_by_device().begin(), ix.raw_count_by_device().end());
    if (said != found) {
      return reject(c.offset, fmt::format("footer says [{}] raw chunks by device, the file holds [{}]",
                                          fmt::join(said, ", "), fmt::join(found, ", ")));
    }
    if (f.frame_count() != ix.frame_count()) return mismatch("frames", f.frame_count(), ix.frame_count());
    if (f.event_count() != ix.event_count()) return mismatch("events", f.event_count(), ix.event_count());
    if (f.startup_count() != ix.startup_count()) {
      return mismatch("start-up copies", f.startup_count(), ix.startup_count());
    }
    if (f.payload_bytes() != ix.payload_bytes()) {
      return mismatch("payload bytes", f.payload_bytes(), ix.payload_bytes());
    }
    // Only now is the footer accepted: its trailer must follow it. A footer without one is bad from its own offset
    // on (its bytes are skipped with the rest, never kept in the middle of a clip).
    if (std::string why = trailer_problem(file_, c.end(), c.offset); !why.empty()) {
      return reject(c.offset, "footer not closing the file: " + why);
    }
    keep_footer(c, std::move(f));
    return false;  // the walk is over
  }

  ClipScan finish() {
    scan_.container_version = reader_.version();
    if (!scan_.first_bad && !scan_.skipped.empty()) {
      scan_.first_bad = BadChunk{scan_.skipped.front().offset, scan_.skipped.front().reason};
    }
    if (!scan_.header && !scan_.first_bad) {
      scan_.first_bad = BadChunk{scan_.good_end, "no header chunk: the clip ends after its preamble"};
    }
    scan_.end = scan_.first_bad ? ScanEnd::bad : reader_.end();
    if (scan_.end == ScanEnd::running) scan_.end = scan_.footer ? ScanEnd::footer : ScanEnd::end_of_data;
    return std::move(scan_);
  }

  std::span<const std::uint8_t> file_;
  ChunkReader reader_;
  const ScanVisitors& visitors_;
  ClipScan scan_;
  std::optional<BadChunk> pending_;  // the chunk accept() just refused
  bool have_time_ = false;
};

}  // namespace

ClipScan scan_clip(std::span<const std::uint8_t> file, const ScanVisitors& visitors) {
  return Scanner(file, visitors).run();
}

std::uint64_t ClipScan::skipped_bytes() const {
  std::uint64_t n = 0;
  for (const SkippedRange& r : skipped) n += r.length;
  return n;
}

std::uint64_t ClipScan::frames_after_damage() const {
  return skipped.empty() ? 0 : index.frame_count() - skipped.front().frames_before;
}

std::string damage_text(const ClipScan& scan) {
  if (!scan.header) {
    return scan.first_bad ? fmt::format("no clip header: offset {}: {}", scan.first_bad->offset, scan.first_bad->reason)
                          : std::string("no clip header");
  }
  if (scan.skipped.empty()) return {};
  std::string out;
  for (const SkippedRange& r : scan.skipped) {
    if (!out.empty()) out += "; ";
    out += fmt::format("bad chunk at offset {} ({}), {} bytes skipped", r.offset, r.reason, r.length);
  }
  const std::uint64_t before = scan.skipped.front().frames_before;
  return out + fmt::format("; {} frames read: {} before the first bad chunk, {} after", scan.index.frame_count(),
                           before, scan.frames_after_damage());
}

std::string skipped_text(const std::vector<SkippedRange>& skipped) {
  std::string out;
  for (const SkippedRange& s : skipped) {
    out += fmt::format("{}skipped {} bytes at offset {} ({})", out.empty() ? "" : "; ", s.length, s.offset, s.reason);
  }
  return out;
}

std::string_view status_name(v1::ClipStatus status) {
  switch (status) {
    case v1::CLIP_STATUS_COMPLETE: return "complete";
    case v1::CLIP_STATUS_INCOMPLETE: return "incomplete";
    case v1::CLIP_STATUS_FAILED: return "failed";
    default: return "unspecified";
  }
}

std::string_view device_name(v1::ClipDevice device) {
  switch (device) {
    case v1::CLIP_DEVICE_CYBERGLOVE: return "cyberglove";
    case v1::CLIP_DEVICE_GYPSY: return "gypsy";
    default: return "unspecified";
  }
}

std::string_view event_kind_name(v1::TrialEventKind kind) {
  switch (kind) {
    case v1::TRIAL_EVENT_START: return "start";
    case v1::TRIAL_EVENT_STOP: return "stop";
    case v1::TRIAL_EVENT_NOTE: return "note";
    case v1::TRIAL_EVENT_DEVICE_LOST: return "device_lost";
    case v1::TRIAL_EVENT_DEVICE_BACK: return "device_back";
    case v1::TRIAL_EVENT_GAP: return "gap";
    case v1::TRIAL_EVENT_FAILED: return "failed";
    case v1::TRIAL_EVENT_INCOMPLETE: return "incomplete";
    case v1::TRIAL_EVENT_RECOVERED: return "recovered";
    default: return "unspecified";
  }
}

std::string clip_state(const ClipScan& scan) {
  if (!scan.header) return scan.first_bad && scan.first_bad->offset == 0 ? "not-a-clip" : "damaged";
  if (scan.first_bad) return "damaged";
  if (scan.footer) return std::string(status_name(scan.footer->status()));
  return "unfinished";
}

}  // namespace graspd::recorder
