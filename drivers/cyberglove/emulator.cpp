// CyberGlove emulator state machine: command parsing, replies with the exact bytes of the protocol table,
// streaming (with `es` records when the period is shorter than a scan), Ctrl-C / Ctrl-R, and the hires stream.
#include "drivers/cyberglove/emulator.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>

namespace graspd::drivers::cyberglove {

GloveEmulator::GloveEmulator(EmulatorConfig config, core::Nanos start_ns)
    : config_(std::move(config)), start_ns_(start_ns) {
  config_.sensors = config_.sensors == 18 ? 18 : 22;
  reset_settings();
}

void GloveEmulator::reset_settings() {
  hw_mask_ = config_.sensors == 18 ? kHardwareMask18 : kHardwareMask22;
  sw_mask_ = hw_mask_;
  reported_ = config_.sensors;
  const auto words = period_words_for_hz(config_.rate_hz);
  w1_ = words.first;
  w2_ = words.second;
  filter_ = status_ = timestamp_ = light_ = usb_ = false;
  multiplier_ = 3;
}

int GloveEmulator::reported_sensors() const {
  return std::min(reported_, std::popcount(hw_mask_ & sw_mask_));
}

RecordFormat GloveEmulator::format() const {
  if (mode_ == Mode::hires_streaming) return RecordFormat{22, false, false, true};
  return RecordFormat{reported_sensors(), timestamp_, status_, false};
}

core::Nanos GloveEmulator::min_period_ns() const {
  const RecordFormat f{reported_sensors(), timestamp_, status_, false};
  return reported_sensors() * kScanNsPerSensor + static_cast<core::Nanos>(f.record_bytes()) * kWireNsPerByte;
}

bool GloveEmulator::too_fast() const {
  const core::Nanos p = period_ns(w1_, w2_);
  return p != 0 && p < min_period_ns();
}

core::Nanos GloveEmulator::stream_period_ns() const {
  if (mode_ == Mode::hires_streaming) return core::kNsPerSec / (30 * multiplier_);
  return std::max(period_ns(w1_, w2_), min_period_ns());
}

core::Nanos GloveEmulator::next_due_ns() const {
  if (mode_ == Mode::restarting) return restart_done_ns_;
  if (streaming()) return next_record_ns_;
  return std::numeric_limits<core::Nanos>::max();
}

std::uint32_t GloveEmulator::ticks_at(core::Nanos now_ns) const {
  const core::Nanos dt = std::max<core::Nanos>(0, now_ns - start_ns_);
  const auto ticks = (dt / core::kNsPerSec) * TickClock::kHz + (dt % core::kNsPerSec) * TickClock::kHz / core::kNsPerSec;
  return static_cast<std::uint32_t>(config_.tick_start + static_cast<std::uint64_t>(ticks));
}

std::uint16_t GloveEmulator::sensor_value(int physical, std::uint64_t frame) const {
  const std::uint16_t top = config_.hires ? 4094 : 255;
  if (!config_.motion.empty()) {
    const auto& row = config_.motion[frame % config_.motion.size()];
    const auto idx = static_cast<std::size_t>(physical);
    const std::uint16_t v = idx < row.size() ? row[idx] : 1;
    return std::clamp<std::uint16_t>(v, 1, top);
  }
  // Built-in open-close cycle: 2 s per cycle at 100 Hz frames, each sensor with its own range.
  const double phase = static_cast<double>(frame % 200) / 200.0;
  const double closure = 0.5 - 0.5 * std::cos(2.0 * 3.14159265358979 * phase);
  const double lo = 30.0 + 3.0 * physical, hi = 200.0 + 2.0 * physical;
  const double v8 = lo + (hi - lo) * closure;
  const double v = config_.hires ? v8 * 16.0 : v8;
  return std::clamp<std::uint16_t>(static_cast<std::uint16_t>(std::lround(v)), 1, top);
}

std::size_t GloveEmulator::command_length(std::span<const std::uint8_t> p) const {
  switch (p[0]) {
    case 'T': return 5;
    case 'M': return 4;
    case 'F': case 'U': case 'D': case 'L': case 'N': case '?': return 2;
    case kHiresPrefix:
      if (!config_.hires) return 1;
      if (p.size() < 2) return 0;
      return (p[1] == 'e' || p[1] == 'm') ? 3 : 2;
    default: return 1;  // G, S, 0x03, 0x12 and unknown bytes
  }
}

void GloveEmulator::receive(std::span<const std::uint8_t> in, core::Nanos now_ns, std::vector<std::uint8_t>& out) {
  for (std::uint8_t b : in) {
    if (mode_ == Mode::restarting) continue;  // the box is rebooting: input is lost
    if (streaming()) {                        // commands are ignored while streaming, except Ctrl-C
      if (b == kCtrlC) {
        mode_ = Mode::idle;
        encode_stop_reply(out);
      }
      continue;
    }
    pending_.push_back(b);
    const std::size_t need = command_length(pending_);
    if (need == 0 || pending_.size() < need) continue;
    execute(pending_, now_ns, out);
    pending_.clear();
  }
}

void GloveEmulator::execute(std::span<const std::uint8_t> cmd, core::Nanos now_ns, std::vector<std::uint8_t>& out) {
  switch (cmd[0]) {
    case kCtrlC: encode_stop_reply(out); return;
    case kCtrlR:
      mode_ = Mode::restarting;
      restart_done_ns_ = now_ns + kRestartNs;
      return;
    case 'G': emit_record('G', now_ns, out); return;
    case 'S':
      mode_ = Mode::streaming;
      next_record_ns_ = now_ns + stream_period_ns();
      return;
    case '?': execute_query(cmd[1], out); return;
    case kHiresPrefix:
      if (config_.hires) {
        execute_hires(cmd, now_ns, out);
        return;
      }
      break;
    case 'T': case 'M': case 'F': case 'U': case 'D': case 'L': case 'N': execute_set(cmd, out); return;
    default: break;
  }
  encode_error(out, '?');
}

void GloveEmulator::execute_set(std::span<const std::uint8_t> cmd, std::vector<std::uint8_t>& out) {
  const std::uint8_t letter = cmd[0];
  if (letter == 'T') {
    w1_ = static_cast<std::uint16_t>((cmd[1] << 8) | cmd[2]);
    w2_ = static_cast<std::uint16_t>((cmd[3] << 8) | cmd[4]);
  } else if (letter == 'M') {
    sw_mask_ = static_cast<std::uint32_t>(cmd[1] | (cmd[2] << 8) | (cmd[3] << 16));
  } else if (letter == 'N') {
    if (cmd[1] < 1 || cmd[1] > std::popcount(hw_mask_)) {
      encode_error(out, 'n');
      return;
    }
    reported_ = cmd[1];
  } else {
    if (cmd[1] > 1) {
      encode_error(out, 'n');
      return;
    }
    const bool on = cmd[1] == 1;
    if (letter == 'F') filter_ = on;
    if (letter == 'U') status_ = on;
    if (letter == 'D') timestamp_ = on;
    if (letter == 'L') light_ = on;
  }
  encode_echo(out, letter);
}

void GloveEmulator::execute_query(std::uint8_t letter, std::vector<std::uint8_t>& out) const {
  auto mask_bytes = [](std::uint32_t m) {
    return std::vector<std::uint8_t>{static_cast<std::uint8_t>(m & 0xFF), static_cast<std::uint8_t>((m >> 8) & 0xFF),
                                     static_cast<std::uint8_t>((m >> 16) & 0xFF)};
  };
  std::vector<std::uint8_t> v;
  switch (letter) {
    case 'G': v = {static_cast<std::uint8_t>(config_.plugged ? 3 : 1)}; break;
    case 'S': v = {static_cast<std::uint8_t>(config_.sensors)}; break;
    case 'N': v = {static_cast<std::uint8_t>(reported_sensors())}; break;
    case 'R': v = {static_cast<std::uint8_t>(config_.right_hand ? 1 : 0)}; break;
    case 'T':
      v = {static_cast<std::uint8_t>(w1_ >> 8), static_cast<std::uint8_t>(w1_ & 0xFF),
           static_cast<std::uint8_t>(w2_ >> 8), static_cast<std::uint8_t>(w2_ & 0xFF)};
      break;
    case 'K': v = mask_bytes(hw_mask_); break;
    case 'M': v = mask_bytes(sw_mask_); break;
    case 'P': {
      const int p1 = 0x80 | (status_ ? 0x04 : 0) | (filter_ ? 0x10 : 0) | (timestamp_ ? 0x20 : 0) |
                     (config_.right_hand ? 0x40 : 0);
      v = {0x00, static_cast<std::uint8_t>(p1), 0x00};
      break;
    }
    case 'i': {
      char text[160];
      std::snprintf(text, sizeof text, "CyberGlove %s emulator (graspd)\r\nSensors: %d\r\nHand: %s\r\n",
                    config_.hires ? "III" : "II", config_.sensors, config_.right_hand ? "right" : "left");
      encode_info(out, text);
      return;
    }
    default: encode_error(out, '?'); return;
  }
  encode_query_reply(out, letter, v);
}

void GloveEmulator::execute_hires(std::span<const std::uint8_t> cmd, core::Nanos now_ns,
                                  std::vector<std::uint8_t>& out) {
  const std::uint8_t letter = cmd[1];
  if (letter == 'e') {
    usb_ = cmd[2] == 'u';
  } else if (letter == 'm') {
    const int m = cmd[2] >= '1' && cmd[2] <= '9' ? cmd[2] - '0' : cmd[2];
    if (m < 1 || m > 9) {
      encode_error(out, 'n');
      return;
    }
    multiplier_ = m;
  } else if (letter == 'S') {
    if (!usb_) {
      encode_error(out, '?');
      return;
    }
    encode_hires_ack(out, letter);
    mode_ = Mode::hires_streaming;
    next_record_ns_ = now_ns + stream_period_ns();
    return;
  } else {
    encode_error(out, '?');
    return;
  }
  encode_hires_ack(out, letter);
}

void GloveEmulator::emit_record(char kind, core::Nanos now_ns, std::vector<std::uint8_t>& out) {
  RecordSpec spec;
  spec.kind = kind;
  const int n = reported_sensors();
  const std::uint32_t enabled = hw_mask_ & sw_mask_;
  for (int slot = 0; slot < 24 && static_cast<int>(spec.raw.size()) < n; ++slot) {
    if (!(enabled & (1u << slot))) continue;
    const int physical = std::popcount(hw_mask_ & ((1u << slot) - 1));
    spec.raw.push_back(std::min<std::uint16_t>(255, sensor_value(physical, frame_)));
  }
  if (timestamp_) spec.ticks = ticks_at(now_ns);
  if (status_) spec.status = GloveStatus{config_.plugged, false, light_};
  if (!config_.plugged) {
    spec.error = 'g';
  } else if (kind == 'S' && too_fast()) {
    spec.error = 's';
  }
  encode_record(out, RecordFormat{n, timestamp_, status_, false}, spec);
  ++frame_;
  ++records_sent_;
}

void GloveEmulator::emit_hires_record(core::Nanos now_ns, std::vector<std::uint8_t>& out) {
  RecordSpec spec;
  for (int i = 0; i < static_cast<int>(kHiresSensors); ++i) spec.raw.push_back(sensor_value(i, frame_));
  const core::Nanos t = std::max<core::Nanos>(0, now_ns - start_ns_);
  const long long sub_ns = core::kNsPerSec / (30 * multiplier_);
  const long long subframes = t / sub_ns;
  const long long frames = subframes / multiplier_;
  const long long secs = frames / 30;
  char tc[32];
  std::snprintf(tc, sizeof tc, "%02lld:%02lld:%02lld:%02lld:%lld", (secs / 3600) % 24, (secs / 60) % 60, secs % 60,
                frames % 30, subframes % multiplier_);
  spec.timecode = tc;
  encode_record(out, RecordFormat{22, false, false, true}, spec);
  ++frame_;
  ++records_sent_;
}

void GloveEmulator::advance(core::Nanos now_ns, std::vector<std::uint8_t>& out) {
  if (mode_ == Mode::restarting) {
    if (now_ns >= restart_done_ns_) {
      mode_ = Mode::idle;
      pending_.clear();
      reset_settings();
      encode_restart_reply(out);
    }
    return;
  }
  if (!streaming()) return;
  const core::Nanos period = stream_period_ns();
  if (now_ns - next_record_ns_ > 20 * period) next_record_ns_ = now_ns;  // far behind: do not flood
  while (next_record_ns_ <= now_ns) {
    if (mode_ == Mode::hires_streaming) {
      emit_hires_record(next_record_ns_, out);
    } else {
      emit_record('S', next_record_ns_, out);
    }
    next_record_ns_ += period;
  }
}

core::Status run_emulator(transport::ByteTransport& link, GloveEmulator& emulator, const std::atomic<bool>& stop,
                          const core::Clock& clock) {
  std::vector<std::uint8_t> out;
  std::array<std::uint8_t, 512> buf;
  while (!stop.load()) {
    const core::Nanos now = clock.now_ns();
    const core::Nanos due = emulator.next_due_ns();
    const core::Nanos wait = std::clamp<core::Nanos>(due - now, 0, 20 * core::kNsPerMs);
    auto r = link.read_some(buf, wait);
    out.clear();
    if (r.status == transport::IoStatus::ok) {
      emulator.receive(std::span<const std::uint8_t>(buf.data(), r.bytes), clock.now_ns(), out);
    } else if (r.status == transport::IoStatus::gone) {
      return core::ok_status();
    } else if (r.status == transport::IoStatus::error) {
      return core::make_error(link.name() + ": emulator read: " + r.message, r.error);
    }
    emulator.advance(clock.now_ns(), out);
    if (out.empty()) continue;
    auto w = link.write_all(out);
    if (w.status == transport::IoStatus::gone) return core::ok_status();
    if (w.status != transport::IoStatus::ok && w.status != transport::IoStatus::timeout) {
      return core::make_error(link.name() + ": emulator write: " + w.message, w.error);
    }
  }
  return core::ok_status();
}

}  // namespace graspd::drivers::cyberglove
