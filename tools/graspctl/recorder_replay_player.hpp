// The device side of `clip replay --serve`: one recorded device played on a pty master. The glove answers the
// driver's start-up commands before the shared timeline starts (from the recording, each recorded command with its
// recorded answer, or as the CyberGlove emulator does); then every device writes its recorded device→host chunks
// at their recorded spacing.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/time.hpp"
#include "drivers/cyberglove/emulator.hpp"
#include "drivers/transport/capture.hpp"
#include "drivers/transport/pty.hpp"

namespace graspd::tools::clip_replay {

struct TimedChunk {
  core::Nanos host_ns = 0;
  std::vector<std::uint8_t> bytes;
};

// The moment the shared timeline started (set once, by whoever opens it); every player waits for it.
struct Timeline {
  std::atomic<core::Nanos> start_ns{0};
  core::Nanos origin_ns = 0;    // recorded host time that plays at start_ns
  core::Nanos length_ns = 0;    // one pass, last chunk − origin + one glove period
  double speed = 1.0;
  bool loop = false;
};

struct PlayerStats {
  std::uint64_t chunks = 0, bytes = 0, passes = 0;
  std::uint64_t dropped_chunks = 0;    // writes that timed out (nobody reading the pty)
  core::Nanos max_late_ns = 0;         // how late a chunk went out after its due time
  std::uint64_t replies = 0;           // glove: start-up exchanges answered
  std::string handshake;               // "recorded" / "emulated" / "" (gypsy)
  std::string problem;                 // a recorded handshake the driver did not follow, a transport error
};

struct PlayerSpec {
  std::string device;                             // cyberglove | gypsy (messages)
  std::vector<TimedChunk> stream;                 // device→host chunks played on the timeline
  std::optional<drivers::transport::Capture> recorded_handshake;      // both directions: the start-up to answer
  std::optional<drivers::cyberglove::EmulatorConfig> emulated_handshake;  // glove without recorded commands
  std::string handshake_source;                   // where recorded_handshake came from (messages)
  core::Nanos reply_timeout_ns = 5 * core::kNsPerSec;
};

// Runs on its own thread. A player with a handshake opens the timeline when the driver has started streaming;
// the others wait for it. Returns at the end of the recording (hanging the pty up) or when `stop` is set.
PlayerStats play_device(drivers::transport::PtyPair& pty, const PlayerSpec& spec, Timeline& timeline,
                        const std::atomic<bool>& stop);

}  // namespace graspd::tools::clip_replay
