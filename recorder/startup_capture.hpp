// StartupCapture: each device's latest start-up exchange (the commands a driver sends when it opens a device and
// the device's answers), kept from the raw chunks and device state changes the recorder is fed whether or not a
// take runs, so every take can carry it (recorder/CLIP_FORMAT.md "Start-up exchange"). Pure: no clock, no I/O.
//
// Per device:
// - A device is live between a live report (CONNECTED / streaming) and the next not-live one (lost,
//   reconnecting, offline). It starts not live.
// - While it is not live, the first host→device chunk begins an exchange; every later chunk of that device, both
//   directions, joins it. Device→host bytes before that first command (a glove left streaming) are not kept.
// - A live report completes the exchange: it becomes the kept one, replacing the previous. A not-live report
//   before that discards it (that attempt failed; the next command begins a new one). So a take opened while a
//   reconnect is half-way still gets the last whole exchange.
// - Bounded: an exchange keeps at most max_bytes (each chunk counts its data plus kChunkCostBytes for its
//   record); chunks past that are dropped and counted, and the exchange completes cut short (truncated()).
// - Traffic while live (streaming records, the Ctrl-C a stopping driver sends) is not kept.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/time.hpp"
#include "graspd/v1/clip.pb.h"

namespace graspd::recorder {

struct StartupExchange {
  v1::ClipDevice device = v1::CLIP_DEVICE_UNSPECIFIED;
  std::vector<v1::RawChunk> chunks;  // arrival order, both directions, as fed (startup not set)
  std::uint64_t bytes = 0;           // data bytes of chunks
  std::uint32_t dropped_chunks = 0;  // past the cap, not kept
  std::uint64_t dropped_bytes = 0;
  core::Nanos live_ns = 0;           // when the live report completed it
  bool truncated() const { return dropped_chunks > 0; }
  core::Nanos first_ns() const { return chunks.empty() ? 0 : chunks.front().host_ns(); }
};

struct StartupCaptureOptions {
  std::size_t max_bytes = 64 * 1024;  // per device and exchange (data + kChunkCostBytes a chunk)
};

class StartupCapture {
 public:
  static constexpr std::size_t kChunkCostBytes = 16;  // what a chunk's record costs beyond its data

  explicit StartupCapture(StartupCaptureOptions options = {}) : options_(options) {}

  void on_raw(const v1::RawChunk& raw);
  void on_device_state(v1::ClipDevice device, bool live, core::Nanos now_ns);

  // The last completed exchange of the device (nullopt before the first one completes).
  const std::optional<StartupExchange>& latest(v1::ClipDevice device) const;
  bool in_progress(v1::ClipDevice device) const;  // an exchange has begun and not completed
  bool live(v1::ClipDevice device) const;

 private:
  struct Device {
    bool live = false;
    std::optional<StartupExchange> pending;
    std::optional<StartupExchange> kept;
    std::size_t pending_cost = 0;
  };
  Device* find(v1::ClipDevice device);
  const Device* find(v1::ClipDevice device) const;

  StartupCaptureOptions options_;
  std::array<Device, 3> devices_{};  // indexed by ClipDevice; UNSPECIFIED is never used
};

// The header's summary of an exchange (ClipHeader.startup).
v1::ClipStartup startup_summary(const StartupExchange& exchange);

}  // namespace graspd::recorder
