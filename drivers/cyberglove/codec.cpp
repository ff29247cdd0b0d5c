// CyberGlove decoder: the per-byte lexer (ground state, stash, rescan after a failed frame) and the tick clock.
#include "drivers/cyberglove/codec.hpp"

#include <algorithm>
#include <cstring>

namespace graspd::drivers::cyberglove {

namespace {
bool is_digit(std::uint8_t b) { return b >= '0' && b <= '9'; }
constexpr std::size_t kTimeColons[] = {2, 5, 8, 11};
bool hires_time_byte_ok(std::size_t pos, std::uint8_t b) {
  for (std::size_t c : kTimeColons) {
    if (pos == c) return b == ':';
  }
  return is_digit(b);
}
}  // namespace

std::size_t RecordFormat::record_bytes() const {
  if (hires) return kHiresRecordBytes;
  return 1 + static_cast<std::size_t>(sensors) + (timestamp ? 5 : 0) + (status ? 1 : 0) + 1;
}

const char* to_string(ReplyKind kind) {
  switch (kind) {
    case ReplyKind::echo: return "echo";
    case ReplyKind::query: return "query";
    case ReplyKind::error: return "error";
    case ReplyKind::info: return "info";
    case ReplyKind::stop: return "stop";
    case ReplyKind::restart: return "restart";
    case ReplyKind::hires_ack: return "hires_ack";
  }
  return "?";
}

int query_value_bytes(std::uint8_t letter) {
  switch (letter) {
    case 'G': case 'S': case 'N': case 'R': return 1;
    case 'T': return 4;
    case 'K': case 'M': case 'P': return 3;
    default: return -1;  // 'i' and anything unknown: text up to the NUL
  }
}

bool is_known_error_code(std::uint8_t code) {
  return code == '?' || code == 'n' || code == 's' || code == 'y' || code == 'g';
}

Decoder::Decoder(RecordFormat format) : format_(format) {}

void Decoder::set_format(RecordFormat format) {
  format_ = format;
  if (format_.hires) format_.sensors = static_cast<int>(kHiresSensors);
  format_.sensors = std::clamp(format_.sensors, 1, static_cast<int>(kMaxSensors));
  frame_ = Frame::none;
  len_ = 0;
}

void Decoder::reset() {
  if (len_ > 0) discard(len_);
  frame_ = Frame::none;
  len_ = 0;
  rescan_len_ = rescan_pos_ = 0;
  expect_ = {};
  at_boundary_ = true;
}

void Decoder::discard(std::uint64_t n) {
  counters_.discarded_bytes += n;
  if (!discarding_) {
    discarding_ = true;
    ++counters_.resyncs;
  }
}

void Decoder::mark_in_sync() {
  discarding_ = false;
  at_boundary_ = true;
  frame_ = Frame::none;
  len_ = 0;
}

Decoder::Frame Decoder::frame_for_lead(std::uint8_t b) const {
  const std::uint8_t cmd = expect_.command;
  if (cmd != 0) {
    if (cmd == '?' && b == '?') return Frame::query;
    if (cmd == kHiresPrefix && b == kHiresPrefix) return Frame::hires_ack;
    if (cmd == kCtrlR && b == kCtrlR) return Frame::restart;
    if (cmd != '?' && cmd != 'G' && cmd != 'S' && cmd != kCtrlC && cmd != kCtrlR && cmd != kHiresPrefix &&
        b == cmd)
      return Frame::echo;
  }
  if (b == kCtrlC) return Frame::stop;
  if (b == 'e') return Frame::error;
  if (format_.hires) return is_digit(b) ? Frame::hires : Frame::none;
  if (b == 'S' || b == 'G') return Frame::record;
  return Frame::none;
}

std::size_t Decoder::next(std::span<const std::uint8_t> in, Event& out) {
  out.kind = EventKind::none;
  while (rescan_pos_ < rescan_len_) {
    const std::uint8_t b = rescan_[rescan_pos_++];
    if (step(b, out)) return 0;
  }
  rescan_len_ = rescan_pos_ = 0;
  std::size_t used = 0;
  while (used < in.size()) {
    if (frame_ == Frame::none && expect_.command == 0 && !format_.hires) {
      // Fast path for whole records in the input: checked and decoded in place (same rules as the byte path).
      const std::size_t n = fast_record(in.data() + used, in.size() - used, out);
      if (n > 0) return used + n;
    }
    const std::uint8_t b = in[used++];
    ++counters_.bytes;
    ++offset_;
    if (step(b, out)) return used;
    if (rescan_len_ > 0) {  // a candidate failed: its tail is fed again before more input
      while (rescan_pos_ < rescan_len_) {
        if (step(rescan_[rescan_pos_++], out)) return used;
      }
      rescan_len_ = rescan_pos_ = 0;
    }
  }
  return used;
}

void Decoder::finish() {
  Event ignored;
  // Bytes waiting to be rescanned are processed first; whatever is still partial is garbage.
  while (rescan_pos_ < rescan_len_) step(rescan_[rescan_pos_++], ignored);
  rescan_len_ = rescan_pos_ = 0;
  if (len_ > 0) {
    if (candidate_at_boundary_ && (frame_ == Frame::record || frame_ == Frame::hires)) ++counters_.bad_records;
    discard(len_);
  }
  frame_ = Frame::none;
  len_ = 0;
}

bool Decoder::step(std::uint8_t b, Event& out) {
  if (frame_ == Frame::none) {
    const Frame f = frame_for_lead(b);
    if (f == Frame::none) {
      discard(1);
      at_boundary_ = (b == 0);
      return false;
    }
    frame_ = f;
    stash_[0] = b;
    len_ = 1;
    // The offset of this byte: bytes fed so far minus what is still waiting to be rescanned.
    start_offset_ = offset_ - 1 - (rescan_len_ - rescan_pos_);
    candidate_at_boundary_ = at_boundary_;
    at_boundary_ = false;
    want_ = 0;
    if (f == Frame::record) want_ = format_.record_bytes();
    if (f == Frame::hires) want_ = kHiresRecordBytes;
    return false;
  }
  if (!accept_byte(b)) {
    // Feed the failed candidate's tail (after its lead byte) and this byte again.
    std::array<std::uint8_t, kMaxTextReply + 8> tmp;
    std::size_t n = 0;
    for (std::size_t i = 1; i < len_; ++i) tmp[n++] = stash_[i];
    tmp[n++] = b;
    for (std::size_t i = rescan_pos_; i < rescan_len_ && n < tmp.size(); ++i) tmp[n++] = rescan_[i];
    std::memcpy(rescan_.data(), tmp.data(), n);
    rescan_len_ = n;
    rescan_pos_ = 0;
    fail_candidate();
    return false;
  }
  return frame_complete(out);
}

void Decoder::fail_candidate() {
  if (candidate_at_boundary_ && (frame_ == Frame::record || frame_ == Frame::hires)) ++counters_.bad_records;
  discard(1);
  frame_ = Frame::none;
  len_ = 0;
  at_boundary_ = false;
}

bool Decoder::accept_byte(std::uint8_t b) {
  const std::size_t pos = len_;
  if (pos >= stash_.size()) return false;
  switch (frame_) {
    case Frame::record: {
      const std::size_t base = format_.record_bytes();
      const auto n = static_cast<std::size_t>(format_.sensors);
      if (pos <= n) {
        if (b == 0) return false;  // sensor bytes are never 0
      } else if (pos == base - 1) {
        if (b == 'e') {
          want_ = base + 2;
        } else if (b != 0) {
          return false;
        }
      } else if (pos == base) {
        if (!is_known_error_code(b)) return false;
      } else if (pos == base + 1) {
        if (b != 0) return false;
      }
      break;
    }
    case Frame::hires:
      if (pos < kHiresTimeChars) {
        if (!hires_time_byte_ok(pos, b)) return false;
      } else if (pos == kHiresTimeChars) {
        if (b != 'S') return false;
      } else if (pos < kHiresRecordBytes - 3) {
        if ((pos - kHiresTimeChars - 1) % 2 == 0 && b > 0x0F) return false;  // 12-bit values, big-endian
      } else {
        static constexpr std::uint8_t tail[3] = {0x0D, 0x0A, 0x00};
        if (b != tail[pos - (kHiresRecordBytes - 3)]) return false;
      }
      break;
    case Frame::echo:
    case Frame::stop:
      if (b != 0) return false;
      break;
    case Frame::error:
      if (pos == 1 && !is_known_error_code(b)) return false;
      if (pos == 2 && b != 0) return false;
      break;
    case Frame::restart: {
      static constexpr std::uint8_t tail[3] = {0x0D, 0x0A, 0x00};
      if (b != tail[pos - 1]) return false;
      break;
    }
    case Frame::hires_ack:
      if (pos == 1 && b == 0) return false;
      if (pos == 2 && b != 0x0D) return false;
      if (pos == 3 && b != 0) return false;
      break;
    case Frame::query:
      if (pos == 1) {
        if (b == 0) return false;
        if (expect_.letter != 0 && b != expect_.letter) return false;
        if (b == 'i') {
          frame_ = Frame::info;
        } else {
          const int vb = query_value_bytes(b);
          want_ = vb < 0 ? 0 : static_cast<std::size_t>(vb) + 3;
        }
      } else if (want_ != 0 && pos == want_ - 1 && b != 0) {
        return false;
      }
      break;
    case Frame::info:
      if (pos >= kMaxTextReply) return false;
      break;
    case Frame::none:
      return false;
  }
  stash_[len_++] = b;
  return true;
}

bool Decoder::frame_complete(Event& out) {
  const std::uint8_t last = stash_[len_ - 1];
  switch (frame_) {
    case Frame::record:
      return len_ == want_ && record_complete(stash_.data(), len_, out);
    case Frame::hires:
      return len_ == kHiresRecordBytes && hires_complete(out);
    case Frame::query:
    case Frame::info:
      if (!(want_ != 0 ? len_ == want_ : (len_ > 2 && last == 0))) return false;
      out.reply.kind = frame_ == Frame::info ? ReplyKind::info : ReplyKind::query;
      out.reply.letter = stash_[1];
      out.reply.value = std::span<const std::uint8_t>(stash_.data() + 2, len_ - 3);
      break;
    case Frame::echo:
    case Frame::stop:
      if (len_ != 2) return false;
      out.reply.kind = frame_ == Frame::echo ? ReplyKind::echo : ReplyKind::stop;
      out.reply.letter = stash_[0];
      out.reply.value = {};
      break;
    case Frame::error:
      if (len_ != 3) return false;
      out.reply.kind = ReplyKind::error;
      out.reply.letter = stash_[1];
      out.reply.value = {};
      break;
    case Frame::restart:
    case Frame::hires_ack:
      if (len_ != 4) return false;
      out.reply.kind = frame_ == Frame::restart ? ReplyKind::restart : ReplyKind::hires_ack;
      out.reply.letter = stash_[1];
      out.reply.value = {};
      break;
    case Frame::none:
      return false;
  }
  out.kind = EventKind::reply;
  out.reply.offset = start_offset_;
  ++counters_.replies;
  mark_in_sync();
  return true;
}

std::size_t Decoder::fast_record(const std::uint8_t* p, std::size_t avail, Event& out) {
  if (p[0] != 'S' && p[0] != 'G') return 0;
  const std::size_t base = format_.record_bytes();
  if (avail < base) return 0;
  const auto n = static_cast<std::size_t>(format_.sensors);
  std::uint8_t all = 0xFF;
  for (std::size_t i = 1; i <= n; ++i) all = static_cast<std::uint8_t>(all & (p[i] != 0 ? 0xFF : 0));
  if (all == 0) return 0;
  std::size_t len = base;
  if (p[base - 1] != 0) {
    if (p[base - 1] != 'e' || avail < base + 2 || !is_known_error_code(p[base]) || p[base + 1] != 0) return 0;
    len = base + 2;
  }
  start_offset_ = offset_;
  counters_.bytes += len;
  offset_ += len;
  record_complete(p, len, out);
  return len;
}

bool Decoder::record_complete(const std::uint8_t* frame, std::size_t len, Event& out) {
  Record& r = out.record;
  const auto n = static_cast<std::size_t>(format_.sensors);
  r.kind = static_cast<char>(frame[0]);
  r.count = static_cast<std::uint8_t>(n);
  for (std::size_t i = 0; i < n; ++i) r.raw[i] = frame[1 + i];
  std::size_t p = 1 + n;
  r.ticks.reset();
  if (format_.timestamp) {
    const std::uint8_t flags = frame[p];
    std::uint32_t t = 0;
    for (unsigned i = 0; i < 4; ++i) {
      const std::uint32_t byte = (flags & (1u << i)) ? 0u : frame[p + 1 + i];
      t |= byte << (8 * i);
    }
    r.ticks = t;
    p += 5;
  }
  r.status.reset();
  if (format_.status) {
    r.status_byte = frame[p];
    r.status = decode_status(frame[p]);
    ++p;
  }
  r.error = len == format_.record_bytes() + 2 ? static_cast<char>(frame[p + 1]) : 0;
  r.timecode[0] = 0;
  r.offset = start_offset_;
  out.kind = EventKind::record;
  ++counters_.records;
  mark_in_sync();
  return true;
}

bool Decoder::hires_complete(Event& out) {
  Record& r = out.record;
  r.kind = 'S';
  r.count = static_cast<std::uint8_t>(kHiresSensors);
  std::memcpy(r.timecode.data(), stash_.data(), kHiresTimeChars);
  for (std::size_t i = 0; i < kHiresSensors; ++i) {
    const std::size_t p = kHiresTimeChars + 1 + 2 * i;
    r.raw[i] = static_cast<std::uint16_t>((stash_[p] << 8) | stash_[p + 1]);
  }
  r.ticks.reset();
  r.status.reset();
  r.error = 0;
  r.offset = start_offset_;
  out.kind = EventKind::record;
  ++counters_.records;
  mark_in_sync();
  return true;
}

std::int64_t TickClock::unwrap(std::uint32_t ticks) {
  if (!started_) {
    started_ = true;
    extended_ = ticks;
  } else {
    extended_ += static_cast<std::int32_t>(ticks - last_);
  }
  last_ = ticks;
  return extended_;
}

std::int64_t TickClock::ticks_to_ns(std::int64_t ticks) {
  constexpr std::int64_t kNs = 1'000'000'000;
  const std::int64_t whole = ticks / kHz;
  const std::int64_t rest = ticks % kHz;
  return whole * kNs + rest * kNs / kHz;
}

std::int64_t TickClock::to_ns(std::uint32_t ticks) { return ticks_to_ns(unwrap(ticks)); }

}  // namespace graspd::drivers::cyberglove
