// What the load tool's devices play: the synthetic load (the Gypsy's one raised-cosine reach, the glove
// emulator's own open-close cycle) or the simulated subject (drivers::sim: SessionExoSource for the Gypsy and the
// subject's hand written into the CyberGlove emulator's records), both on the load tool's own timing.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/time.hpp"
#include "drivers/cyberglove/codec.hpp"
#include "drivers/cyberglove/emulator.hpp"
#include "drivers/gypsy/channel_source.hpp"
#include "drivers/gypsy/emulator.hpp"
#include "drivers/sim/session.hpp"

namespace graspd::bench {

class LoadMotion {
 public:
  virtual ~LoadMotion() = default;
  virtual std::string describe() const = 0;
  virtual drivers::cyberglove::EmulatorConfig glove_config() const = 0;
  virtual drivers::gypsy::EmulatorConfig exo_config() const = 0;
  // The Gypsy's channels at stream time t (ns since the first frame, which is session time 0).
  virtual drivers::gypsy::ChannelSource& exo_source() = 0;
  // False: the glove emulator's own values go out as they are.
  virtual bool sets_hand() const = 0;
  // Writes the hand at session time session_ns into the glove data records in `bytes` (records of `format`).
  // False (bytes unchanged) when `bytes` holds anything but whole data records.
  virtual bool set_hand(std::vector<std::uint8_t>& bytes, const drivers::cyberglove::RecordFormat& format,
                        core::Nanos session_ns) = 0;
};

// The synthetic load (--tree synthetic): drivers::gypsy::ArmMotionSource on an 18-channel suit, the glove
// emulator's built-in cycle.
std::unique_ptr<LoadMotion> synthetic_motion();

// The simulated subject playing `sequence` (which should loop; it must outlive the motion) with device clocks
// that do not drift (the load tool's timing is its own).
std::unique_ptr<LoadMotion> sim_motion(const drivers::sim::TrialSequence& sequence);

}  // namespace graspd::bench
