// The simulated subject's two device byte streams made offline (no ptys, no waiting): the bytes the glove and the
// exoskeleton would send, each stamped with the host time it would arrive (device clock drift and arrival jitter
// as the rig has them), and those bytes decoded back into core samples by the devices' own codecs. Used to write
// bundled data sets and by tests that need many trials fast.
#pragma once

#include <cstdint>
#include <vector>

#include "core/samples.hpp"
#include "core/time.hpp"
#include "drivers/cyberglove/codec.hpp"
#include "drivers/sim/rig.hpp"
#include "drivers/sim/session.hpp"

namespace graspd::drivers::sim {

struct TimedBytes {
  core::Nanos host_ns = 0;          // arrival on the host clock
  std::vector<std::uint8_t> bytes;  // one glove record or one exoskeleton serial frame
};

struct OfflineStreams {
  cyberglove::RecordFormat glove_format;  // as the driver configures the glove: timestamp and status on
  core::Nanos glove_period_ns = 10 * core::kNsPerMs;
  int exo_channels = 0;
  int exo_rate_hz = 120;
  std::vector<TimedBytes> glove;
  std::vector<TimedBytes> exo;
};

// Session time [0, end_ns) of `sequence`, session time 0 at host time t0_ns. Glove records every
// glove_period_ns of glove device time; exoskeleton frames at options.exo_rate_hz of exo device time.
OfflineStreams make_offline_streams(const TrialSequence& sequence, const RigOptions& options, core::Nanos t0_ns,
                                    core::Nanos end_ns, core::Nanos glove_period_ns = 10 * core::kNsPerMs);

struct DecodedSamples {
  std::vector<core::GloveSample> glove;  // host_ns = arrival, device_ns from the record's ticks
  std::vector<core::ExoSample> exo;      // device_ns = unwrapped counter × nominal period
  std::uint64_t glove_bad = 0, exo_bad = 0;  // what the codecs rejected (0 for the simulator's own bytes)
};

// The streams through the cyberglove and gypsy codecs, as the drivers would decode them.
DecodedSamples decode_offline(const OfflineStreams& streams);

}  // namespace graspd::drivers::sim
