// JSON-lines formatting of Gypsy frames and totals (integers only, so no JSON library is needed).
#include "drivers/gypsy/report.hpp"

#include <cstdio>
#include <span>

namespace graspd::drivers::gypsy {

namespace {

void append_common(std::string& out, std::uint16_t counter, std::uint8_t flags, std::span<const std::uint16_t> ch,
                   const std::array<std::int16_t, 3>* gyro) {
  out += "{\"counter\":" + std::to_string(counter) + ",\"flags\":" + std::to_string(flags) + ",\"channels\":[";
  for (std::size_t i = 0; i < ch.size(); ++i) {
    if (i) out += ',';
    out += std::to_string(ch[i]);
  }
  out += "],\"gyro\":";
  if (gyro) {
    out += '[' + std::to_string((*gyro)[0]) + ',' + std::to_string((*gyro)[1]) + ',' + std::to_string((*gyro)[2]) +
           ']';
  } else {
    out += "null";
  }
}

}  // namespace

std::string frame_json(const Frame& frame) {
  std::string out;
  append_common(out, frame.counter, frame.flags, frame.values(), frame.gyro_present ? &frame.gyro_centi_dps : nullptr);
  out += '}';
  return out;
}

std::string sample_json(const core::ExoSample& s, bool with_host) {
  std::string out;
  append_common(out, s.counter, s.flags, s.values(), s.gyro ? &*s.gyro : nullptr);
  out += ",\"device_ns\":" + std::to_string(s.device_ns);
  if (with_host) out += ",\"host_ns\":" + std::to_string(s.host_ns);
  out += '}';
  return out;
}

std::string totals_json(std::uint64_t frames, std::uint64_t discarded_bytes, std::uint64_t bad_frames,
                        std::uint64_t gaps) {
  return "{\"frames\":" + std::to_string(frames) + ",\"discarded_bytes\":" + std::to_string(discarded_bytes) +
         ",\"bad_frames\":" + std::to_string(bad_frames) + ",\"gaps\":" + std::to_string(gaps) + "}";
}

std::string health_json(const Health& h, bool with_rate) {
  std::string out = totals_json(h.frames, h.discarded_bytes, h.bad_frames, h.gaps);
  out.pop_back();
  out += ",\"lost_frames\":" + std::to_string(h.lost_frames) + ",\"reconnects\":" + std::to_string(h.reconnects);
  if (with_rate) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", h.rate_hz);
    out += ",\"rate_hz\":";
    out += buf;
  }
  out += '}';
  return out;
}

}  // namespace graspd::drivers::gypsy
