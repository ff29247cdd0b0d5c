// Gypsy emulator: frames from a ChannelSource, streamed at the nominal rate to serial and/or CAN sinks.
#include "drivers/gypsy/emulator.hpp"

#include <algorithm>

#include <spdlog/spdlog.h>

namespace graspd::drivers::gypsy {

FrameGenerator::FrameGenerator(EmulatorConfig config, ChannelSource& source) : config_(config), source_(source) {
  config_.channels = std::clamp(config_.channels, 1, kMaxChannels);
  config_.rate_hz = std::max(1, config_.rate_hz);
}

std::optional<Frame> FrameGenerator::next() {
  SourceFrame s;
  if (!source_.next(index_, time_of(index_), s)) return std::nullopt;
  Frame f;
  f.counter = static_cast<std::uint16_t>(config_.first_counter + index_);
  f.channel_count = static_cast<std::uint8_t>(config_.channels);
  std::copy_n(s.channels.begin(), config_.channels, f.channels.begin());
  f.flags = s.contacts & 0x0F;
  if (config_.gyro) {
    f.gyro_present = true;
    f.flags |= kFlagGyro;
    f.gyro_centi_dps = s.gyro_centi_dps.value_or(std::array<std::int16_t, 3>{0, 0, 0});
  }
  ++index_;
  return f;
}

std::vector<transport::CanFrame> to_can_frames(const Frame& frame, std::uint32_t base_id, core::Nanos first_host_ns,
                                               core::Nanos spacing_ns) {
  std::array<CanRecord, kMaxCanGroups + 1> recs;
  const std::size_t n = encode_can(frame, base_id, recs);
  std::vector<transport::CanFrame> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    out[k].id = recs[k].id;
    out[k].dlc = recs[k].dlc;
    out[k].data = recs[k].data;
    out[k].host_ns = first_host_ns + static_cast<core::Nanos>(k) * spacing_ns;
  }
  return out;
}

namespace {

// Sleeps until `due_ns` in slices, so a stop request is seen within 50 ms. False when stopped.
bool wait_until(core::Nanos due_ns, const core::Clock& clock, const transport::Sleeper& sleeper,
                const std::atomic<bool>* stop) {
  while (true) {
    if (stop && stop->load()) return false;
    const core::Nanos left = due_ns - clock.now_ns();
    if (left <= 0) return true;
    sleeper(std::min(left, 50 * core::kNsPerMs));
  }
}

void send_serial(transport::ByteTransport& port, const Frame& f, RunStats& stats) {
  std::array<std::uint8_t, kMaxFrameBytes> buf;
  const std::size_t n = encode_serial(f, buf);
  const transport::IoResult r = port.write_all({buf.data(), n});
  if (r.status == transport::IoStatus::ok) return;
  ++stats.serial_write_failures;
  stats.last_error = "gypsy emulator " + port.name() + ": write: " + r.message;
  if (r.status == transport::IoStatus::gone) stats.sink_gone = true;
  if (stats.serial_write_failures == 1 || stats.sink_gone) spdlog::warn("{}", stats.last_error);
}

void send_can(const EmulatorSinks& sinks, const FrameGenerator& gen, const Frame& f, core::Nanos host_ns,
              RunStats& stats) {
  for (const transport::CanFrame& cf :
       to_can_frames(f, gen.config().can_base_id, host_ns, gen.config().can_frame_spacing_ns)) {
    const core::Status st = sinks.can(cf);
    if (!st) {
      ++stats.can_write_failures;
      stats.last_error = "gypsy emulator: CAN sink: " + st.error().message;
      if (stats.can_write_failures == 1) spdlog::warn("{}", stats.last_error);
      return;
    }
  }
}

}  // namespace

RunStats run_emulator(FrameGenerator& gen, const EmulatorSinks& sinks, const RunOptions& options,
                      const core::Clock& clock, const transport::Sleeper& sleeper, const std::atomic<bool>* stop) {
  RunStats stats;
  const core::Nanos start = options.realtime ? clock.now_ns() : options.host_base_ns;
  while (!(stop && stop->load())) {
    const core::Nanos t = gen.time_of(gen.frames_made());
    if (options.duration_ns > 0 && t >= options.duration_ns) break;
    if (options.realtime && !wait_until(start + t, clock, sleeper, stop)) break;
    const std::optional<Frame> f = gen.next();
    if (!f) break;
    const core::Nanos host_ns = options.realtime ? clock.now_ns() : start + t;
    if (sinks.serial) send_serial(*sinks.serial, *f, stats);
    if (sinks.can) send_can(sinks, gen, *f, host_ns, stats);
    ++stats.frames;
    if (stats.sink_gone) break;
  }
  return stats;
}

}  // namespace graspd::drivers::gypsy
