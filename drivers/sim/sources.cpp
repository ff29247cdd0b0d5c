// Emulator sources fed by the simulated session (see sources.hpp).
#include "drivers/sim/sources.hpp"

#include <algorithm>

namespace graspd::drivers::sim {

bool SessionExoSource::next(std::int64_t /*index*/, core::Nanos t_ns, gypsy::SourceFrame& out) {
  const core::Nanos t = clock_.true_ns(t_ns);
  const PoseSwitch::State held = poses_ ? poses_->get() : PoseSwitch::State{};
  if (end_after_pass_ && held.pose == HeldPose::reach && !sequence_.loops() &&
      t - held.since_ns > sequence_.pass_duration_ns()) {
    return false;
  }
  const PoseSample s = pose_sample(sequence_, held.pose, held.since_ns, t);
  const std::vector<std::uint16_t> raw = exo_counts(sequence_.subject().exo, s.arm);
  out.channels.fill(2048);
  std::copy_n(raw.begin(), std::min(raw.size(), out.channels.size()), out.channels.begin());
  out.contacts = gypsy::kFlagLeftHeel | gypsy::kFlagLeftBall | gypsy::kFlagRightHeel | gypsy::kFlagRightBall;
  return true;
}

std::vector<std::uint16_t> glove_values_at(const TrialSequence& sequence, const DeviceClockModel& glove_clock,
                                           core::Nanos device_ns, const PoseSwitch* poses) {
  const PoseSwitch::State held = poses ? poses->get() : PoseSwitch::State{};
  const PoseSample s = pose_sample(sequence, held.pose, held.since_ns, glove_clock.true_ns(device_ns));
  return glove_counts(s.glove_raw, sequence.subject().glove.sensors);
}

bool replace_record_values(std::vector<std::uint8_t>& bytes, const cyberglove::RecordFormat& format,
                           std::span<const std::uint16_t> values) {
  if (format.hires) return false;
  cyberglove::Decoder decoder(format);
  decoder.expect_records();
  std::vector<std::uint8_t> rebuilt;
  std::span<const std::uint8_t> in(bytes);
  while (!in.empty()) {
    cyberglove::Event ev;
    in = in.subspan(decoder.next(in, ev));
    if (ev.kind == cyberglove::EventKind::none) break;
    if (ev.kind != cyberglove::EventKind::record || ev.record.error != 0) return false;
    cyberglove::RecordSpec spec;
    spec.kind = ev.record.kind;
    spec.ticks = ev.record.ticks;
    if (ev.record.status) spec.status = *ev.record.status;
    spec.raw.resize(static_cast<std::size_t>(format.sensors), 1);
    for (std::size_t i = 0; i < spec.raw.size() && i < values.size(); ++i) {
      spec.raw[i] = std::clamp<std::uint16_t>(values[i], 1, 255);
    }
    cyberglove::encode_record(rebuilt, format, spec);
  }
  if (!in.empty() || decoder.counters().discarded_bytes != 0 || rebuilt.size() != bytes.size()) return false;
  bytes = std::move(rebuilt);
  return true;
}

}  // namespace graspd::drivers::sim
