// The simulated subject as the two emulators see it: a Gypsy ChannelSource and the CyberGlove's sensor values,
// both read from one session timeline through their own (drifting) device clocks.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "drivers/cyberglove/codec.hpp"
#include "drivers/gypsy/channel_source.hpp"
#include "drivers/sim/poses.hpp"
#include "drivers/sim/session.hpp"

namespace graspd::drivers::sim {

// Frame at device stream time t_ns → the subject at session time exo_clock.true_ns(t_ns) → 12-bit channels.
// Both feet on the ground. With end_after_pass, a sequence that does not loop ends after one pass; otherwise the
// subject stays in its final rest pose and the suit keeps streaming. With `poses`, the subject does what the
// switch says (a held calibration pose, or the trials from the switch's time).
class SessionExoSource final : public gypsy::ChannelSource {
 public:
  SessionExoSource(const TrialSequence& sequence, DeviceClockModel exo_clock, bool end_after_pass = true,
                   const PoseSwitch* poses = nullptr)
      : sequence_(sequence), clock_(exo_clock), end_after_pass_(end_after_pass), poses_(poses) {}
  bool next(std::int64_t index, core::Nanos t_ns, gypsy::SourceFrame& out) override;

 private:
  const TrialSequence& sequence_;
  DeviceClockModel clock_;
  bool end_after_pass_ = true;
  const PoseSwitch* poses_ = nullptr;
};

// The glove's 8-bit sensor values (wire order, glove.sensors of them) at glove device time device_ns (under
// `poses` when given, as SessionExoSource).
std::vector<std::uint16_t> glove_values_at(const TrialSequence& sequence, const DeviceClockModel& glove_clock,
                                           core::Nanos device_ns, const PoseSwitch* poses = nullptr);

// The CyberGlove emulator streams its own motion; this rewrites the sensor values of every data record in
// `bytes` (records of `format`) with `values`, keeping kind, timestamp and status. Returns false (bytes left as
// they were) when `bytes` holds anything but whole data records.
bool replace_record_values(std::vector<std::uint8_t>& bytes, const cyberglove::RecordFormat& format,
                           std::span<const std::uint16_t> values);

}  // namespace graspd::drivers::sim
