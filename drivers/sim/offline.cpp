// Offline device streams of the simulated subject and their decoding (see offline.hpp).
#include "drivers/sim/offline.hpp"

#include <algorithm>

#include "drivers/cyberglove/sample.hpp"
#include "drivers/gypsy/codec.hpp"
#include "drivers/gypsy/emulator.hpp"
#include "drivers/gypsy/sample.hpp"
#include "drivers/sim/sources.hpp"

namespace graspd::drivers::sim {
namespace {

core::Nanos jitter(SimRandom& rng, core::Nanos jitter_ns) {
  return jitter_ns <= 0 ? 0 : static_cast<core::Nanos>(rng.uniform(-1.0, 1.0) * static_cast<double>(jitter_ns));
}

std::uint32_t ticks_of(core::Nanos device_ns) {
  const auto t = (device_ns / core::kNsPerSec) * core::kGloveTickHz +
                 (device_ns % core::kNsPerSec) * core::kGloveTickHz / core::kNsPerSec;
  return static_cast<std::uint32_t>(t);
}

void make_glove_stream(const TrialSequence& seq, const RigOptions& o, core::Nanos t0, core::Nanos end,
                       OfflineStreams& out) {
  const core::Subject& subject = seq.subject();
  out.glove_format = cyberglove::RecordFormat{static_cast<int>(subject.glove.sensors), true, true, false};
  SimRandom rng(o.seed * 2 + 1);
  for (core::Nanos device = out.glove_period_ns;; device += out.glove_period_ns) {
    const core::Nanos sampled = o.glove_clock.true_ns(device);
    if (sampled >= end) break;
    cyberglove::RecordSpec spec;
    const std::vector<std::uint16_t> v = glove_values_at(seq, o.glove_clock, device);
    spec.raw.assign(v.begin(), v.end());
    spec.ticks = ticks_of(device);
    spec.status = cyberglove::GloveStatus{true, false, false};
    TimedBytes tb;
    tb.host_ns = t0 + sampled + jitter(rng, o.jitter_ns);
    cyberglove::encode_record(tb.bytes, out.glove_format, spec);
    out.glove.push_back(std::move(tb));
  }
}

void make_exo_stream(const TrialSequence& seq, const RigOptions& o, core::Nanos t0, core::Nanos end,
                     OfflineStreams& out) {
  out.exo_channels = static_cast<int>(seq.subject().exo.channels());
  out.exo_rate_hz = o.exo_rate_hz;
  SessionExoSource source(seq, o.exo_clock);
  gypsy::EmulatorConfig config;
  config.channels = out.exo_channels;
  config.rate_hz = o.exo_rate_hz;
  gypsy::FrameGenerator gen(config, source);
  SimRandom rng(o.seed * 2 + 2);
  for (;;) {
    const core::Nanos sampled = o.exo_clock.true_ns(gen.time_of(gen.frames_made()));
    if (sampled >= end) break;
    const std::optional<gypsy::Frame> f = gen.next();
    if (!f) break;
    out.exo.push_back({t0 + sampled + jitter(rng, o.jitter_ns), gypsy::encode_serial(*f)});
  }
}

}  // namespace

OfflineStreams make_offline_streams(const TrialSequence& sequence, const RigOptions& options, core::Nanos t0_ns,
                                    core::Nanos end_ns, core::Nanos glove_period_ns) {
  OfflineStreams out;
  out.glove_period_ns = glove_period_ns;
  make_glove_stream(sequence, options, t0_ns, end_ns, out);
  make_exo_stream(sequence, options, t0_ns, end_ns, out);
  return out;
}

DecodedSamples decode_offline(const OfflineStreams& streams) {
  DecodedSamples d;
  cyberglove::Decoder glove(streams.glove_format);
  glove.expect_records();
  cyberglove::RecordClock clock(streams.glove_format.hires);
  for (const TimedBytes& tb : streams.glove) {
    std::span<const std::uint8_t> in(tb.bytes);
    while (!in.empty()) {
      cyberglove::Event ev;
      in = in.subspan(glove.next(in, ev));
      if (ev.kind != cyberglove::EventKind::record) continue;
      d.glove.push_back(clock.sample(ev.record, tb.host_ns));
    }
  }
  d.glove_bad = glove.counters().bad_records + glove.counters().discarded_bytes;
  gypsy::SerialDecoder exo;
  gypsy::FrameClock frames(streams.exo_rate_hz);
  for (const TimedBytes& tb : streams.exo) {
    exo.feed(tb.bytes, [&](const gypsy::Frame& f, std::uint32_t) { d.exo.push_back(frames.sample(f, tb.host_ns)); });
  }
  d.exo_bad = exo.stats().bad_frames + exo.stats().discarded_bytes;
  return d;
}

}  // namespace graspd::drivers::sim
