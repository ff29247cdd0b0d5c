// Gypsy raw frame v1: serial encoder/decoder and CAN encoder/reassembler (see codec.hpp, docs/device-gypsy.md).
#include "drivers/gypsy/codec.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

namespace graspd::drivers::gypsy {

namespace {

void put_u16_le(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}

std::uint16_t get_u16_le(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

bool valid_count(int n) { return n >= 1 && n <= kMaxChannels; }

}  // namespace

bool operator==(const Frame& a, const Frame& b) {
  if (a.counter != b.counter || a.flags != b.flags || a.channel_count != b.channel_count ||
      a.gyro_present != b.gyro_present) {
    return false;
  }
  if (a.gyro_present && a.gyro_centi_dps != b.gyro_centi_dps) return false;
  return std::equal(a.channels.begin(), a.channels.begin() + a.channel_count, b.channels.begin());
}

std::uint16_t crc16_ccitt_false(std::span<const std::uint8_t> bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t b : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ (b << 8));
    for (int i = 0; i < 8; ++i) {
      crc = (crc & 0x8000) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021) : static_cast<std::uint16_t>(crc << 1);
    }
  }
  return crc;
}

std::size_t serial_frame_size(int channels, bool gyro) {
  return kHeaderBytes + 2 * static_cast<std::size_t>(channels) + (gyro ? kGyroBytes : 0) + kCrcBytes;
}

std::size_t encode_serial(const Frame& frame, std::span<std::uint8_t> out) {
  if (!valid_count(frame.channel_count)) return 0;
  const std::size_t size = serial_frame_size(frame.channel_count, frame.gyro_present);
  if (out.size() < size) return 0;
  std::uint8_t* p = out.data();
  p[0] = kSync0;
  p[1] = kSync1;
  p[2] = kFormatVersion;
  p[3] = frame.channel_count;
  put_u16_le(p + 4, frame.counter);
  p[6] = frame.gyro_present ? (frame.flags | kFlagGyro) : (frame.flags & ~kFlagGyro & 0xFF);
  std::uint8_t* q = p + kHeaderBytes;
  for (int i = 0; i < frame.channel_count; ++i, q += 2) put_u16_le(q, frame.channels[i]);
  if (frame.gyro_present) {
    for (int i = 0; i < 3; ++i, q += 2) put_u16_le(q, static_cast<std::uint16_t>(frame.gyro_centi_dps[i]));
  }
  const std::uint16_t crc = crc16_ccitt_false({p + 2, size - 4});
  q[0] = static_cast<std::uint8_t>(crc >> 8);  // big-endian
  q[1] = static_cast<std::uint8_t>(crc & 0xFF);
  return size;
}

std::vector<std::uint8_t> encode_serial(const Frame& frame) {
  std::vector<std::uint8_t> out(kMaxFrameBytes);
  out.resize(encode_serial(frame, out));
  return out;
}

std::uint32_t CounterTracker::observe(std::uint16_t counter) {
  std::uint32_t lost = 0;
  if (last) {
    const std::uint32_t d = delta(*last, counter);
    if (d != 1) {
      ++gaps;
      if (d != 0 && d < 32768) {
        lost = d - 1;
        lost_frames += lost;
      }
    }
  }
  last = counter;
  return lost;
}

// ---------------------------------------------------------------- serial decoder

void SerialDecoder::drop(std::size_t n) {
  if (!hunting_) ++stats_.resyncs;
  hunting_ = true;
  stats_.discarded_bytes += n;
  head_ += n;
}

void SerialDecoder::compact() {
  if (head_ == 0) return;
  std::memmove(buf_.data(), buf_.data() + head_, len_ - head_);
  len_ -= head_;
  head_ = 0;
}

SerialDecoder::Parse SerialDecoder::parse_one(Frame& out) {
  const std::size_t avail = len_ - head_;
  if (avail == 0) return Parse::need_more;
  const std::uint8_t* p = buf_.data() + head_;
  if (p[0] != kSync0) {
    const auto* g = static_cast<const std::uint8_t*>(std::memchr(p, kSync0, avail));
    drop(g ? static_cast<std::size_t>(g - p) : avail);
    return Parse::dropped;
  }
  if (avail < 2) return Parse::need_more;
  if (p[1] != kSync1) {
    drop(1);
    return Parse::dropped;
  }
  if (avail < 4) return Parse::need_more;
  if (p[2] != kFormatVersion || !valid_count(p[3])) {
    ++(p[2] != kFormatVersion ? stats_.bad_version : stats_.bad_count);
    ++stats_.bad_frames;
    drop(1);  // hunt again from the byte after the failed sync
    return Parse::dropped;
  }
  if (avail < kHeaderBytes) return Parse::need_more;
  const int n = p[3];
  const bool gyro = (p[6] & kFlagGyro) != 0;
  const std::size_t size = serial_frame_size(n, gyro);
  if (avail < size) return Parse::need_more;
  const std::uint16_t stored = static_cast<std::uint16_t>((p[size - 2] << 8) | p[size - 1]);
  if (crc16_ccitt_false({p + 2, size - 4}) != stored) {
    ++stats_.bad_crc;
    ++stats_.bad_frames;
    drop(1);
    return Parse::dropped;
  }
  out.counter = get_u16_le(p + 4);
  out.flags = p[6];
  out.channel_count = static_cast<std::uint8_t>(n);
  const std::uint8_t* q = p + kHeaderBytes;
  for (int i = 0; i < n; ++i, q += 2) out.channels[i] = get_u16_le(q);
  out.gyro_present = gyro;
  out.gyro_centi_dps = {};
  if (gyro) {
    for (int i = 0; i < 3; ++i, q += 2) out.gyro_centi_dps[i] = static_cast<std::int16_t>(get_u16_le(q));
  }
  head_ += size;
  hunting_ = false;
  ++stats_.frames;
  return Parse::frame;
}

SerialDecoder::Step SerialDecoder::step(std::span<const std::uint8_t> in, Frame& out) {
  Step s;
  while (true) {
    const Parse r = parse_one(out);
    if (r == Parse::frame) {
      s.frame = true;
      s.lost_before = tracker_.observe(out.counter);
      return s;
    }
    if (r == Parse::dropped) continue;
    if (s.consumed == in.size()) return s;  // need more and nothing left to give
    if (head_ == len_) {
      head_ = len_ = 0;
    } else if (buf_.size() - len_ < kMaxFrameBytes) {
      compact();
    }
    const std::size_t take = std::min(buf_.size() - len_, in.size() - s.consumed);
    std::memcpy(buf_.data() + len_, in.data() + s.consumed, take);
    len_ += take;
    s.consumed += take;
  }
}

void SerialDecoder::finish() {
  const std::size_t left = len_ - head_;
  if (left >= 2) {  // parse_one leaves only a buffered frame start ("GY...") behind
    ++stats_.truncated;
    ++stats_.bad_frames;
  }
  if (left > 0) drop(left);
  head_ = len_ = 0;
  hunting_ = false;
}

// ---------------------------------------------------------------- CAN

std::size_t encode_can(const Frame& frame, std::uint32_t base_id, std::span<CanRecord> out) {
  if (!valid_count(frame.channel_count)) return 0;
  const int groups = can_group_count(frame.channel_count);
  if (out.size() < static_cast<std::size_t>(groups) + 1) return 0;
  CanRecord sync;
  sync.id = base_id;
  sync.dlc = 3;
  put_u16_le(sync.data.data(), frame.counter);
  sync.data[2] = frame.flags;
  out[0] = sync;
  for (int k = 0; k < groups; ++k) {
    CanRecord g;
    g.id = base_id + 1 + static_cast<std::uint32_t>(k);
    g.dlc = 8;
    for (int j = 0; j < 4; ++j) {
      const int ch = 4 * k + j;
      put_u16_le(g.data.data() + 2 * j, ch < frame.channel_count ? frame.channels[ch] : 0);
    }
    out[1 + k] = g;
  }
  return static_cast<std::size_t>(groups) + 1;
}

std::vector<CanRecord> encode_can(const Frame& frame, std::uint32_t base_id) {
  std::vector<CanRecord> out(kMaxCanGroups + 1);
  out.resize(encode_can(frame, base_id, out));
  return out;
}

CanReassembler::CanReassembler(CanConfig config) : config_(config) {
  config_.channels = std::clamp(config_.channels, 1, kMaxChannels);
  groups_ = can_group_count(config_.channels);
}

void CanReassembler::drop_pending() {
  if (!pending_) return;
  ++stats_.bad_frames;
  stats_.missing_groups += static_cast<std::uint64_t>(groups_ - std::popcount(have_mask_));
  stats_.discarded_bytes += pending_bytes_;
  pending_ = false;
}

void CanReassembler::finish() { drop_pending(); }

CanReassembler::Step CanReassembler::on_sync(const CanRecord& rec) {
  drop_pending();
  if (rec.dlc < 3) {
    ++stats_.malformed;
    stats_.discarded_bytes += rec.dlc;
    return {};
  }
  pending_ = true;
  have_mask_ = 0;
  pending_bytes_ = rec.dlc;
  work_ = Frame{};
  work_.counter = get_u16_le(rec.data.data());
  work_.flags = rec.data[2];
  work_.channel_count = static_cast<std::uint8_t>(config_.channels);
  return {};
}

CanReassembler::Step CanReassembler::on_group(int k, const CanRecord& rec, Frame& out) {
  if (!pending_ || k >= groups_) {
    ++stats_.orphan_groups;
    stats_.discarded_bytes += rec.dlc;
    return {};
  }
  const int first = 4 * k;
  const int in_group = std::min(4, config_.channels - first);
  if (rec.dlc < 2 * in_group) {
    ++stats_.malformed;
    stats_.discarded_bytes += rec.dlc;
    return {};
  }
  const auto bit = static_cast<std::uint16_t>(1u << k);
  if (have_mask_ & bit) {
    ++stats_.duplicate_groups;
    stats_.discarded_bytes += rec.dlc;
    for (int j = 0; j < in_group; ++j) {
      if (work_.channels[first + j] != get_u16_le(rec.data.data() + 2 * j)) {
        drop_pending();  // two different values for one channel: the frame cannot be trusted
        return {};
      }
    }
    return {};
  }
  for (int j = 0; j < in_group; ++j) work_.channels[first + j] = get_u16_le(rec.data.data() + 2 * j);
  have_mask_ |= bit;
  pending_bytes_ += rec.dlc;
  if (std::popcount(have_mask_) < groups_) return {};
  pending_ = false;
  ++stats_.frames;
  out = work_;
  return {true, tracker_.observe(out.counter)};
}

CanReassembler::Step CanReassembler::feed(const CanRecord& rec, Frame& out) {
  if (rec.extended || rec.id < config_.base_id || rec.id > config_.base_id + kMaxCanGroups) {
    ++stats_.foreign;
    return {};
  }
  if (rec.id == config_.base_id) return on_sync(rec);
  return on_group(static_cast<int>(rec.id - config_.base_id - 1), rec, out);
}

}  // namespace graspd::drivers::gypsy
