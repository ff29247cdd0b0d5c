// Replay, device side: a clip's raw chunks of one device back through that device's real codec (CyberGlove
// records in the format the clip header's options say; Gypsy serial frames or the CAN frame set) into core
// samples stamped with the chunk's recorded host time, with the codec's counts and where in the clip it
// found bad bytes. The start-up exchange a take carries (RawChunk.startup) is counted, never decoded: it is from
// before the take, and its records would be frames the take does not hold.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/samples.hpp"
#include "graspd/v1/clip.pb.h"
#include "recorder/clip_replay_walk.hpp"

namespace graspd::recorder {

struct DeviceReplay {
  v1::ClipDevice device = v1::CLIP_DEVICE_UNSPECIFIED;
  std::string name;                    // cyberglove | gypsy
  std::string format;                  // what the codec was told, e.g. "sensors 22, timestamp, status" / "serial"
  bool in_header = false;              // the header lists this device
  std::uint64_t chunks_from = 0, chunks_to = 0;  // raw chunks device→host / host→device
  std::uint64_t bytes_from = 0, bytes_to = 0;
  std::uint64_t handshake_bytes = 0;   // device→host bytes amid the take's host→device chunks (replies)
  std::uint64_t startup_chunks = 0;    // the copied start-up exchange (RawChunk.startup), both directions:
  std::uint64_t startup_bytes = 0;     // not decoded (its replies and early records are from before the take)
  std::uint64_t records = 0;           // good records (glove) or frames (gypsy) decoded
  std::uint64_t bad_records = 0;       // frames the codec rejected (wrong length, CRC, incomplete CAN set)
  std::uint64_t discarded_bytes = 0;   // bytes that made no good record
  std::uint64_t resyncs = 0;
  std::uint64_t gaps = 0;              // gypsy: counter jumps; glove: tick steps over 1.5 recorded periods
  std::uint64_t lost_frames = 0;       // gypsy: frames missing by the counter
  std::uint64_t gap_events = 0;        // TRIAL_EVENT_GAP / DEVICE_LOST events the recorder wrote for it
  std::vector<std::uint64_t> bad_chunk_offsets;  // clip offsets of raw chunks where the codec lost bytes (≤ 16)
  std::int64_t first_host_ns = 0, last_host_ns = 0;  // of the device→host chunks
};

struct DecodedDevices {
  DeviceReplay glove, exo;
  std::vector<core::GloveSample> glove_samples;  // arrival order
  std::vector<core::ExoSample> exo_samples;
};

// Decodes every raw chunk of `clip` (header options: glove sensors / timestamp / status / hires, where they are
// silent what the clip's start-up exchange says (clip_replay_startup.hpp); gypsy channels,
// rate_hz (default 120), can_base_id (default 0x300); CAN when the device's transport is "can" or a chunk has a
// CAN id). Never fails: what cannot be decoded is counted.
DecodedDevices decode_devices(const ClipContents& clip);

}  // namespace graspd::recorder
