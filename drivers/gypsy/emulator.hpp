// The Gypsy suit emulator: frame generation (pure: a ChannelSource and a frame index in, codec Frames out) and a
// runner that streams them at the nominal rate to a byte transport (a pty master) and/or a CAN sink (a candump
// writer), as the real suit streams: continuously, nothing is read back.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "core/result.hpp"
#include "core/time.hpp"
#include "drivers/gypsy/channel_source.hpp"
#include "drivers/gypsy/codec.hpp"
#include "drivers/transport/replay_timing.hpp"
#include "drivers/transport/transport.hpp"

namespace graspd::drivers::gypsy {

struct EmulatorConfig {
  int channels = 18;                 // the upper-body suit of docs/device-gypsy.md (the arm uses channels 0..6)
  int rate_hz = 120;                 // the default upper-body rate
  bool gyro = false;                 // serial frames carry the gyro block (the CAN frame set never does)
  std::uint16_t first_counter = 0;   // counter of the first frame (set near 65535 to exercise the wrap)
  std::uint32_t can_base_id = kDefaultCanBaseId;
  // Time between the CAN frames of one exoskeleton frame: one 8-byte classic frame at 1 Mbit/s (~130 bits).
  core::Nanos can_frame_spacing_ns = 130 * core::kNsPerUs;
};

// Frame k: counter first_counter + k (mod 65536), channels from the source at t = k / rate.
class FrameGenerator {
 public:
  FrameGenerator(EmulatorConfig config, ChannelSource& source);
  // The next frame, or nullopt when the source has ended.
  std::optional<Frame> next();
  std::int64_t frames_made() const { return index_; }
  // Stream time of frame k, ns since the first frame (exact integer arithmetic).
  core::Nanos time_of(std::int64_t k) const { return k * core::kNsPerSec / config_.rate_hz; }
  const EmulatorConfig& config() const { return config_; }

 private:
  EmulatorConfig config_;
  ChannelSource& source_;
  std::int64_t index_ = 0;
};

// The CAN frames of one exoskeleton frame as the transport carries them, the k-th stamped at
// first_host_ns + k × spacing.
std::vector<transport::CanFrame> to_can_frames(const Frame& frame, std::uint32_t base_id, core::Nanos first_host_ns,
                                               core::Nanos spacing_ns);

struct EmulatorSinks {
  transport::ByteTransport* serial = nullptr;                        // e.g. the pty master; may be null
  std::function<core::Status(const transport::CanFrame&)> can;       // e.g. a CandumpWriter; may be empty
};

struct RunOptions {
  bool realtime = true;          // pace frames on the clock; false: as fast as possible (writing a log file)
  core::Nanos duration_ns = 0;   // stop after this much stream time (0 = until the source ends or stop)
  core::Nanos host_base_ns = 0;  // not realtime: host time of the first frame (CAN log stamps)
};

struct RunStats {
  std::uint64_t frames = 0;
  std::uint64_t serial_write_failures = 0;  // frames (or parts) the serial sink did not take (nobody reading)
  std::uint64_t can_write_failures = 0;
  std::string last_error;                   // names the sink and the failure
  bool sink_gone = false;                   // the serial sink hung up: the run stopped
};

// Streams frames until the source ends, duration_ns passes, `stop` becomes true or the serial sink is gone.
RunStats run_emulator(FrameGenerator& gen, const EmulatorSinks& sinks, const RunOptions& options,
                      const core::Clock& clock, const transport::Sleeper& sleeper,
                      const std::atomic<bool>* stop = nullptr);

}  // namespace graspd::drivers::gypsy
