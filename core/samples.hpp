// Device samples as drivers hand them to the clocks and fusion: raw values plus host and device time (int64 ns).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "core/subject.hpp"
#include "core/time.hpp"

namespace graspd::core {

// CyberGlove timestamp timer: 115200 Hz, 32-bit, wraps after ~10.4 h (docs/device-cyberglove.md).
inline constexpr std::int64_t kGloveTickHz = 115'200;

// Unwrapped tick count → ns since tick 0 (exact integer arithmetic; no overflow for ~2500 years of ticks).
constexpr Nanos glove_ticks_to_ns(std::int64_t ticks) {
  return (ticks / kGloveTickHz) * kNsPerSec + (ticks % kGloveTickHz) * kNsPerSec / kGloveTickHz;
}

// Extends a wrapping N-bit device counter (glove ticks: 32, exoskeleton frame counter: 16) to int64.
// Each step forward is taken as less than half the range (a backward step of < half range is a step back).
template <unsigned Bits>
class CounterUnwrapper {
  static_assert(Bits > 0 && Bits < 63);

 public:
  std::int64_t unwrap(std::uint64_t raw) {
    constexpr std::int64_t range = std::int64_t{1} << Bits;
    const auto value = static_cast<std::int64_t>(raw & static_cast<std::uint64_t>(range - 1));
    if (!started_) {
      started_ = true;
      last_ = value;
      return last_;
    }
    std::int64_t delta = value - (last_ & (range - 1));
    if (delta >= range / 2) delta -= range;
    if (delta < -range / 2) delta += range;
    last_ += delta;
    return last_;
  }
  void reset() { started_ = false; last_ = 0; }

 private:
  bool started_ = false;
  std::int64_t last_ = 0;
};

// One glove record. raw[0..sensors) in wire order; 8-bit records give 1..255, the hi-res USB stream 1..4094.
struct GloveSample {
  Nanos host_ns = 0;                      // CLOCK_MONOTONIC at arrival of the record's last byte
  std::optional<Nanos> device_ns;         // device time, ns (unwrapped ticks × 1/115200 s, or hi-res timecode)
  std::optional<std::uint32_t> ticks;     // raw 32-bit timestamp count, when the D option is on
  std::optional<std::uint8_t> status;     // status byte, when the U option is on
  std::uint8_t sensors = 0;               // number of valid entries in raw
  std::array<std::uint16_t, kMaxGloveSensors> raw{};

  std::span<const std::uint16_t> values() const { return {raw.data(), sensors}; }
};

// One exoskeleton frame. raw[0..channels) are 12-bit counts (0..4095).
struct ExoSample {
  Nanos host_ns = 0;                      // CLOCK_MONOTONIC at arrival of the frame's last byte
  std::uint16_t counter = 0;              // frame counter as sent (wraps at 65536)
  Nanos device_ns = 0;                    // unwrapped counter × nominal frame period
  std::uint8_t flags = 0;                 // foot contacts, gyro-present bit (docs/device-gypsy.md)
  std::optional<std::array<std::int16_t, 3>> gyro;  // 0.01 °/s, x y z, when present
  std::uint8_t channels = 0;              // number of valid entries in raw
  std::array<std::uint16_t, kMaxExoChannels> raw{};

  std::span<const std::uint16_t> values() const { return {raw.data(), channels}; }
};

}  // namespace graspd::core
