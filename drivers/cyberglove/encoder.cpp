// CyberGlove encoder: records of every option combination (with the timestamp NUL escape), replies, errors,
// hires records and the binary commands. The decoder's exact inverse; used by the emulator and fixture writers.
#include <algorithm>
#include <cmath>

#include "drivers/cyberglove/codec.hpp"

namespace graspd::drivers::cyberglove {

std::uint8_t encode_status(const GloveStatus& s) {
  return static_cast<std::uint8_t>(0x80 | (s.light ? 0x04 : 0) | (s.wrist_switch ? 0x02 : 0) | (s.plugged ? 0x01 : 0));
}

GloveStatus decode_status(std::uint8_t b) {
  return GloveStatus{(b & 0x01) != 0, (b & 0x02) != 0, (b & 0x04) != 0};
}

namespace {
void encode_timestamp(std::vector<std::uint8_t>& out, std::uint32_t ticks, const TimestampStyle& style) {
  std::uint8_t flags = style.top_bit ? 0x80 : 0x00;
  std::uint8_t bytes[4];
  for (unsigned i = 0; i < 4; ++i) {
    bytes[i] = static_cast<std::uint8_t>(ticks >> (8 * i));
    if (bytes[i] == 0) {
      flags = static_cast<std::uint8_t>(flags | (1u << i));
      bytes[i] = style.placeholder == 0 ? 0x01 : style.placeholder;
    }
  }
  out.push_back(flags);
  out.insert(out.end(), bytes, bytes + 4);
}

void encode_hires(std::vector<std::uint8_t>& out, const RecordSpec& spec) {
  std::string tc = spec.timecode;
  tc.resize(kHiresTimeChars, '0');
  out.insert(out.end(), tc.begin(), tc.end());
  out.push_back('S');
  for (std::size_t i = 0; i < kHiresSensors; ++i) {
    const std::uint16_t v = i < spec.raw.size() ? static_cast<std::uint16_t>(spec.raw[i] & 0x0FFF) : 1;
    out.push_back(static_cast<std::uint8_t>(v >> 8));
    out.push_back(static_cast<std::uint8_t>(v & 0xFF));
  }
  out.push_back(0x0D);
  out.push_back(0x0A);
  out.push_back(0x00);
}
}  // namespace

void encode_record(std::vector<std::uint8_t>& out, const RecordFormat& format, const RecordSpec& spec) {
  if (format.hires) {
    encode_hires(out, spec);
    return;
  }
  out.push_back(static_cast<std::uint8_t>(spec.kind));
  for (int i = 0; i < format.sensors; ++i) {
    const auto idx = static_cast<std::size_t>(i);
    out.push_back(idx < spec.raw.size() ? static_cast<std::uint8_t>(spec.raw[idx]) : 0x80);
  }
  if (format.timestamp) encode_timestamp(out, spec.ticks.value_or(0), spec.style);
  if (format.status) out.push_back(encode_status(spec.status.value_or(GloveStatus{true, false, false})));
  if (spec.error != 0) {
    out.push_back('e');
    out.push_back(static_cast<std::uint8_t>(spec.error));
  }
  out.push_back(0x00);
}

void encode_echo(std::vector<std::uint8_t>& out, std::uint8_t letter) {
  out.push_back(letter);
  out.push_back(0x00);
}

void encode_query_reply(std::vector<std::uint8_t>& out, std::uint8_t letter, std::span<const std::uint8_t> value) {
  out.push_back('?');
  out.push_back(letter);
  out.insert(out.end(), value.begin(), value.end());
  out.push_back(0x00);
}

void encode_error(std::vector<std::uint8_t>& out, std::uint8_t code) {
  out.push_back('e');
  out.push_back(code);
  out.push_back(0x00);
}

void encode_info(std::vector<std::uint8_t>& out, const std::string& text) {
  out.push_back('?');
  out.push_back('i');
  out.push_back(0x0D);
  out.push_back(0x0A);
  for (char c : text) {
    if (c != 0) out.push_back(static_cast<std::uint8_t>(c));
  }
  out.push_back(0x00);
}

void encode_stop_reply(std::vector<std::uint8_t>& out) {
  out.push_back(kCtrlC);
  out.push_back(0x00);
}

void encode_restart_reply(std::vector<std::uint8_t>& out) {
  for (std::uint8_t b : {kCtrlR, std::uint8_t{0x0D}, std::uint8_t{0x0A}, std::uint8_t{0x00}}) out.push_back(b);
}

void encode_hires_ack(std::vector<std::uint8_t>& out, std::uint8_t letter) {
  for (std::uint8_t b : {kHiresPrefix, letter, std::uint8_t{0x0D}, std::uint8_t{0x00}}) out.push_back(b);
}

std::vector<std::uint8_t> command_period(std::uint16_t w1, std::uint16_t w2) {
  return {'T', static_cast<std::uint8_t>(w1 >> 8), static_cast<std::uint8_t>(w1 & 0xFF),
          static_cast<std::uint8_t>(w2 >> 8), static_cast<std::uint8_t>(w2 & 0xFF)};
}

std::vector<std::uint8_t> command_flag(std::uint8_t letter, bool on) {
  return {letter, static_cast<std::uint8_t>(on ? 1 : 0)};
}

std::vector<std::uint8_t> command_mask(std::uint32_t mask) {
  return {'M', static_cast<std::uint8_t>(mask & 0xFF), static_cast<std::uint8_t>((mask >> 8) & 0xFF),
          static_cast<std::uint8_t>((mask >> 16) & 0xFF)};
}

std::vector<std::uint8_t> command_query(std::uint8_t letter) { return {'?', letter}; }

std::pair<std::uint16_t, std::uint16_t> period_words_for_hz(double hz) {
  if (!(hz > 0.0)) return {0, 0};
  const double ticks = std::max(1.0, std::round(static_cast<double>(TickClock::kHz) / hz));
  const double w2 = std::ceil(ticks / 65535.0);
  const double w1 = std::clamp(std::round(ticks / w2), 1.0, 65535.0);
  return {static_cast<std::uint16_t>(w1), static_cast<std::uint16_t>(w2)};
}

std::int64_t period_ns(std::uint16_t w1, std::uint16_t w2) {
  return TickClock::ticks_to_ns(static_cast<std::int64_t>(w1) * static_cast<std::int64_t>(w2));
}

}  // namespace graspd::drivers::cyberglove
